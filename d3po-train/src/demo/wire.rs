//! Telemetry (policy → server) and control (server → policy) payloads of the
//! demo's iceoryx2 publish-subscribe services.
//!
//! Both are fixed-size `#[repr(C)]` structs (`ZeroCopySend`), so a sample is
//! one copy into shared memory with no serialisation; variable-length vectors
//! are fixed arrays plus a length field. The first word is a magic/version
//! tag, and [`Telemetry::decode`] checks every length, so a foreign or
//! corrupted sample is an error, never an out-of-bounds read or a wrong plot.

use anyhow::{bail, ensure};
use d3po_infer::limits::{MAX_ACTION_DIM, MAX_PREF_DIM};
use iceoryx2::prelude::*;
use serde::Serialize;

/// Observation values a telemetry sample carries. Every native env fits
/// (building-9d has 29); a larger env is refused at start-up with a clear
/// message rather than truncated silently.
pub const MAX_DEMO_OBS: usize = 256;

const TELEMETRY_MAGIC: u32 = u32::from_le_bytes(*b"D3T1");
const CONTROL_MAGIC: u32 = u32::from_le_bytes(*b"D3C1");

/// One environment step as published by the policy process.
#[repr(C)]
#[derive(Clone, Copy, Debug, ZeroCopySend)]
#[type_name("D3poDemoTelemetryV1")]
pub struct Telemetry {
    magic: u32,
    pid: u32,
    episode: u64,
    episode_seed: u64,
    reset_gen: u64,
    step: u64,
    pref_seq: u64,
    obs_len: u32,
    action_len: u32,
    reward_len: u32,
    done: u32,
    pref: [f32; MAX_PREF_DIM],
    reward: [f32; MAX_PREF_DIM],
    ret: [f32; MAX_PREF_DIM],
    obs: [f32; MAX_DEMO_OBS],
    action: [f32; MAX_ACTION_DIM],
}

/// The decoded, owned form of a [`Telemetry`] sample (also its JSON on the page).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Process id of the policy process that took the step.
    pub pid: u32,
    /// Episodes this policy process has started, 0 for the first.
    pub episode: u64,
    /// Seed of the episode's reset (`--seed` + episode index, kept by a reset).
    pub episode_seed: u64,
    /// Last reset generation (a control counter) the policy has applied.
    pub reset_gen: u64,
    /// Index of the step in its episode, 0 for the first.
    pub step: u64,
    /// Sequence number of the ω the action was computed with (0: the uniform default).
    pub pref_seq: u64,
    /// The episode ended with this step.
    pub done: bool,
    /// The normalised ω the action was computed with.
    pub pref: Vec<f32>,
    /// The step's reward vector.
    pub reward: Vec<f32>,
    /// Undiscounted return of the episode so far, per objective.
    #[serde(rename = "return")]
    pub ret: Vec<f32>,
    /// Observation after the step (what the page draws).
    pub obs: Vec<f32>,
    /// The action taken (for a discrete env, one value: the index).
    pub action: Vec<f32>,
}

impl Telemetry {
    /// Packs a frame; fails if a vector exceeds its slot or ω and the reward
    /// vectors disagree in length.
    pub fn encode(f: &Frame) -> anyhow::Result<Telemetry> {
        let m = f.reward.len();
        ensure!(
            m <= MAX_PREF_DIM && f.pref.len() == m && f.ret.len() == m,
            "telemetry: ω ({}), reward ({m}) and return ({}) must have one length ≤ {MAX_PREF_DIM}",
            f.pref.len(),
            f.ret.len()
        );
        ensure!(
            f.obs.len() <= MAX_DEMO_OBS,
            "telemetry: {} observation values, the demo carries at most {MAX_DEMO_OBS}",
            f.obs.len()
        );
        ensure!(
            f.action.len() <= MAX_ACTION_DIM,
            "telemetry: {} action values, at most {MAX_ACTION_DIM}",
            f.action.len()
        );
        let mut t = Telemetry {
            magic: TELEMETRY_MAGIC,
            pid: f.pid,
            episode: f.episode,
            episode_seed: f.episode_seed,
            reset_gen: f.reset_gen,
            step: f.step,
            pref_seq: f.pref_seq,
            obs_len: f.obs.len() as u32,
            action_len: f.action.len() as u32,
            reward_len: m as u32,
            done: u32::from(f.done),
            pref: [0.0; MAX_PREF_DIM],
            reward: [0.0; MAX_PREF_DIM],
            ret: [0.0; MAX_PREF_DIM],
            obs: [0.0; MAX_DEMO_OBS],
            action: [0.0; MAX_ACTION_DIM],
        };
        t.pref[..m].copy_from_slice(&f.pref);
        t.reward[..m].copy_from_slice(&f.reward);
        t.ret[..m].copy_from_slice(&f.ret);
        t.obs[..f.obs.len()].copy_from_slice(&f.obs);
        t.action[..f.action.len()].copy_from_slice(&f.action);
        Ok(t)
    }

    /// Unpacks a sample, checking the tag and every length.
    pub fn decode(&self) -> anyhow::Result<Frame> {
        if self.magic != TELEMETRY_MAGIC {
            bail!("telemetry: wrong tag {:#010x}", self.magic);
        }
        let (m, n_obs, n_act) = (
            self.reward_len as usize,
            self.obs_len as usize,
            self.action_len as usize,
        );
        ensure!(
            m <= MAX_PREF_DIM && n_obs <= MAX_DEMO_OBS && n_act <= MAX_ACTION_DIM,
            "telemetry: lengths out of range (reward {m}, obs {n_obs}, action {n_act})"
        );
        ensure!(self.done <= 1, "telemetry: done flag {}", self.done);
        Ok(Frame {
            pid: self.pid,
            episode: self.episode,
            episode_seed: self.episode_seed,
            reset_gen: self.reset_gen,
            step: self.step,
            pref_seq: self.pref_seq,
            done: self.done == 1,
            pref: self.pref[..m].to_vec(),
            reward: self.reward[..m].to_vec(),
            ret: self.ret[..m].to_vec(),
            obs: self.obs[..n_obs].to_vec(),
            action: self.action[..n_act].to_vec(),
        })
    }
}

/// The controls in force, as *state* (not events): the server republishes
/// it on every change and periodically, so a policy process that starts (or
/// restarts) late still gets it, and a lost sample costs nothing.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("D3poDemoControlV1")]
pub struct Control {
    magic: u32,
    paused: u32,
    steps_per_second: f32,
    _reserved: u32,
    reset_gen: u64,
}

/// Decoded [`Control`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ControlState {
    /// Stop stepping (the process keeps polling controls).
    pub paused: bool,
    /// Target step rate.
    pub steps_per_second: f32,
    /// Incremented by each "reset episode": a policy that sees a new value
    /// restarts its current episode (same seed, so trade-offs can be compared
    /// on identical weather). A fresh policy process adopts the value it
    /// first sees without resetting.
    pub reset_gen: u64,
}

/// Slowest and fastest step rates the demo accepts.
pub const SPEED_RANGE: std::ops::RangeInclusive<f32> = 0.5..=1000.0;

impl ControlState {
    /// Packs the state.
    pub fn encode(&self) -> Control {
        Control {
            magic: CONTROL_MAGIC,
            paused: u32::from(self.paused),
            steps_per_second: self.steps_per_second,
            _reserved: 0,
            reset_gen: self.reset_gen,
        }
    }

    /// Unpacks and checks a control sample.
    pub fn decode(c: &Control) -> anyhow::Result<ControlState> {
        ensure!(
            c.magic == CONTROL_MAGIC,
            "control: wrong tag {:#010x}",
            c.magic
        );
        ensure!(c.paused <= 1, "control: paused flag {}", c.paused);
        ensure!(
            SPEED_RANGE.contains(&c.steps_per_second),
            "control: speed {} outside {SPEED_RANGE:?}",
            c.steps_per_second
        );
        Ok(ControlState {
            paused: c.paused == 1,
            steps_per_second: c.steps_per_second,
            reset_gen: c.reset_gen,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            pid: 4242,
            episode: 3,
            episode_seed: 10,
            reset_gen: 2,
            step: 479,
            pref_seq: u64::MAX - 1,
            done: true,
            pref: vec![0.25, 0.75],
            reward: vec![-1.5, f32::MIN_POSITIVE],
            ret: vec![-100.0, 3.0],
            obs: (0..29).map(|i| i as f32 / 29.0).collect(),
            action: vec![-1.0; 23],
        }
    }

    #[test]
    fn telemetry_round_trips() {
        let f = frame();
        assert_eq!(Telemetry::encode(&f).unwrap().decode().unwrap(), f);
        let empty = Frame {
            pref: vec![],
            reward: vec![],
            ret: vec![],
            obs: vec![],
            action: vec![],
            done: false,
            ..f
        };
        assert_eq!(Telemetry::encode(&empty).unwrap().decode().unwrap(), empty);
    }

    #[test]
    fn telemetry_rejects_oversized_or_mismatched_vectors() {
        let mut f = frame();
        f.obs = vec![0.0; MAX_DEMO_OBS + 1];
        assert!(Telemetry::encode(&f).is_err());
        let mut f = frame();
        f.pref.push(0.0);
        assert!(Telemetry::encode(&f).is_err());
        let mut f = frame();
        f.action = vec![0.0; MAX_ACTION_DIM + 1];
        assert!(Telemetry::encode(&f).is_err());
    }

    #[test]
    fn corrupted_telemetry_is_an_error() {
        let good = Telemetry::encode(&frame()).unwrap();
        let mut t = good;
        t.magic ^= 1;
        assert!(t.decode().is_err());
        let mut t = good;
        t.obs_len = MAX_DEMO_OBS as u32 + 1;
        assert!(t.decode().is_err());
        let mut t = good;
        t.reward_len = MAX_PREF_DIM as u32 + 1;
        assert!(t.decode().is_err());
        let mut t = good;
        t.done = 7;
        assert!(t.decode().is_err());
    }

    #[test]
    fn control_round_trips_and_checks() {
        let s = ControlState {
            paused: true,
            steps_per_second: 12.5,
            reset_gen: 9,
        };
        assert_eq!(ControlState::decode(&s.encode()).unwrap(), s);
        let mut c = s.encode();
        c.steps_per_second = f32::NAN;
        assert!(ControlState::decode(&c).is_err());
        let mut c = s.encode();
        c.magic = 0;
        assert!(ControlState::decode(&c).is_err());
        let mut c = s.encode();
        c.paused = 2;
        assert!(ControlState::decode(&c).is_err());
    }
}

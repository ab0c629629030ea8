//! The policy process (`d3po-train demo-policy`, started by `demo`): steps
//! the environment with the model, reads ω from the preference blackboard
//! every step — the path a C controller uses — and publishes one telemetry
//! sample per step.
//!
//! It exits when its parent (the server) is gone, so a killed server leaves
//! no orphan stepping forever.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow};
use d3po_infer::ipc::{PrefSubscriber, PrefUpdate};

use super::ipc::{self, ServiceNames};
use super::model;
use super::wire::{ControlState, Frame, Telemetry};
use crate::env::{Action, ActionSpace, EnvOptions, make};
use crate::eval::policy_eval::PreferencePolicy;

/// What the policy process needs.
pub struct PolicyOptions {
    /// Model file.
    pub model: PathBuf,
    /// Environment id (default: the model's).
    pub env: Option<String>,
    /// Environment options.
    pub env_options: EnvOptions,
    /// Service names of this demo instance.
    pub services: ServiceNames,
    /// Episode `k` is reset with seed `seed + k`.
    pub seed: u64,
    /// Step rate until the server's control state arrives.
    pub steps_per_second: f32,
    /// Process id of the server: the policy process exits once its parent is
    /// no longer this process (None: whoever the parent is at start-up).
    pub parent_pid: Option<u32>,
}

/// How long to sleep between control polls while paused.
const PAUSED_POLL: Duration = Duration::from_millis(10);

/// Runs until the parent process exits (then returns `Ok`) or an error.
pub fn run(opts: PolicyOptions) -> anyhow::Result<()> {
    // Given by the server, because a server killed while this process starts
    // up would otherwise be missed (the orphan's parent at start-up is init).
    let parent = opts
        .parent_pid
        .unwrap_or_else(std::os::unix::process::parent_id);
    let checked = model::load(&opts.model, opts.env.as_deref(), &opts.env_options)?;
    let mut storage = vec![0f32; checked.bytes.len() / 4 + 1];
    let mut policy = d3po_infer::Policy::from_bytes_into(&checked.bytes, &mut storage)
        .map_err(|e| anyhow!("{e}"))?;
    let spec = checked.spec.clone();
    let mut env = make(&checked.env_id, opts.env_options.clone())?;

    let node = ipc::node()?;
    let telemetry = ipc::telemetry(&node, &opts.services.telemetry)?
        .publisher_builder()
        .create()
        .map_err(|e| anyhow!("telemetry publisher: {e:?}"))?;
    let control = ipc::control(&node, &opts.services.control)?
        .subscriber_builder()
        .create()
        .map_err(|e| anyhow!("control subscriber: {e:?}"))?;
    let mut prefs = PrefSubscriber::open(&opts.services.pref)
        .with_context(|| format!("opening the preference channel {}", opts.services.pref))?;

    let m = spec.reward_dim();
    let mut pref = vec![1.0 / m as f64; m];
    let mut pref_seq = 0u64;
    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; m];
    let mut ret = vec![0.0f64; m];
    let mut action = vec![0.0; spec.action_space.len()];
    let mut state = ControlState {
        paused: false,
        steps_per_second: opts.steps_per_second,
        reset_gen: 0,
    };
    let mut seen_control = false;
    let mut episode = 0u64;
    let mut step = 0u64;
    let pid = std::process::id();
    env.reset(Some(opts.seed), &mut obs)?;
    let mut next = Instant::now();

    loop {
        if std::os::unix::process::parent_id() != parent {
            return Ok(());
        }
        // The newest control state wins; a fresh process adopts the reset
        // generation it first sees instead of resetting.
        while let Some(sample) = control
            .receive()
            .map_err(|e| anyhow!("control receive: {e:?}"))?
        {
            match ControlState::decode(&sample) {
                Ok(c) => {
                    if seen_control && c.reset_gen != state.reset_gen {
                        env.reset(Some(opts.seed.wrapping_add(episode)), &mut obs)?;
                        ret.iter_mut().for_each(|r| *r = 0.0);
                        step = 0;
                    }
                    seen_control = true;
                    state = c;
                }
                Err(e) => eprintln!("demo-policy: ignoring a control sample: {e:#}"),
            }
        }
        if state.paused {
            std::thread::sleep(PAUSED_POLL);
            next = Instant::now();
            continue;
        }
        match prefs.poll() {
            PrefUpdate::Changed { seq, pref: p } => {
                pref = p.as_slice().iter().map(|&x| f64::from(x)).collect();
                pref_seq = seq;
            }
            PrefUpdate::Rejected { seq, error } => {
                eprintln!("demo-policy: preference update {seq} rejected ({error}); keeping ω")
            }
            PrefUpdate::Unchanged => {}
        }
        PreferencePolicy::act(&mut policy, &obs, &pref, &mut action)?;
        let info = match spec.action_space {
            ActionSpace::Discrete { n } => {
                let a = action[0];
                anyhow::ensure!(
                    a.is_finite() && a >= 0.0 && a.fract() == 0.0 && a < n as f64,
                    "the policy chose discrete action {a}, expected an integer in 0..{n}"
                );
                let a = a as usize;
                env.step(Action::Discrete(a), &mut obs, &mut reward)?
            }
            ActionSpace::Box(_) => env.step(Action::Continuous(&action), &mut obs, &mut reward)?,
        };
        ret.iter_mut().zip(&reward).for_each(|(g, r)| *g += r);
        let frame = Frame {
            pid,
            episode,
            episode_seed: opts.seed.wrapping_add(episode),
            reset_gen: state.reset_gen,
            step,
            pref_seq,
            done: info.done(),
            pref: pref.iter().map(|&x| x as f32).collect(),
            reward: reward.iter().map(|&x| x as f32).collect(),
            ret: ret.iter().map(|&x| x as f32).collect(),
            obs: obs.iter().map(|&x| x as f32).collect(),
            action: action.iter().map(|&x| x as f32).collect(),
        };
        if let Err(e) = telemetry.send_copy(Telemetry::encode(&frame)?) {
            eprintln!("demo-policy: telemetry not sent: {e:?}");
        }
        step += 1;
        if info.done() {
            episode += 1;
            step = 0;
            ret.iter_mut().for_each(|r| *r = 0.0);
            env.reset(Some(opts.seed.wrapping_add(episode)), &mut obs)?;
        }
        // Fixed-rate pacing; after a stall, restart the schedule instead of
        // bursting to catch up.
        let period = Duration::from_secs_f32(1.0 / state.steps_per_second);
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else if now - next > period {
            next = now;
        }
    }
}

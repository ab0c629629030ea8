//! What every locomotion env here (Hopper, Ant, Humanoid, Swimmer) does the same way
//! around its own observation and reward: the spec from the model, the
//! episode state (reset, set state, "needs a reset" after a termination),
//! the checks and the clipping of each step's action, the options every env
//! has (`frame_skip`, ranges), and NumPy's `np.clip`.
//!
//! An env owns a [`Locomotion`] and calls, per step: [`Locomotion::begin_step`]
//! (checks, clips the action, returns it as given for the control cost),
//! [`Locomotion::simulate`] (`do_simulation` with the clipped action), then
//! computes its terms and ends with [`Locomotion::end_step`].

use rand_chacha::ChaCha8Rng;

use super::sim::Sim;
use crate::env::checks::{check_len, clip_continuous};
use crate::env::seeding;
use crate::env::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, StepInfo};

/// How `reset_model` perturbs the initial state.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ResetNoise {
    /// `init + U(−s, s)` for positions and velocities (Hopper, Humanoid, Swimmer).
    Uniform,
    /// Positions `init + U(−s, s)`, velocities `init + s · N(0, 1)` (Ant).
    UniformNormal,
}

/// The simulation of one env with its spec and episode state.
pub(crate) struct Locomotion {
    pub(crate) spec: EnvSpec,
    pub(crate) sim: Sim,
    rng: ChaCha8Rng,
    /// The action clipped to the box: MuJoCo's control.
    ctrl: Vec<f64>,
    /// An episode is running (reset done, not terminated).
    active: bool,
}

impl Locomotion {
    /// Compiles `xml` for env `id` with `frame_skip` physics steps per env
    /// step; the observation has `obs_dim(&sim)` entries. The action box is
    /// the actuators' `ctrlrange`; the reference point −100 per objective and
    /// γ = 0.99, the paper's App. I as the bridge reports its ids
    /// (`env::gym::protocol`'s table; an env outside it sets its own).
    pub(crate) fn new(
        id: &str,
        xml: &str,
        frame_skip: usize,
        objectives: &[&str],
        obs_dim: impl FnOnce(&Sim) -> usize,
    ) -> Result<Self, EnvError> {
        if frame_skip == 0 {
            return Err(EnvError::BadOption {
                env: id.to_string(),
                message: "frame_skip=0: must be at least 1".into(),
            });
        }
        let sim = Sim::load(id, xml, frame_skip)?;
        let range = sim.ctrl_range();
        let spec = EnvSpec {
            id: id.to_string(),
            obs_space: BoxSpace::uniform(obs_dim(&sim), f64::NEG_INFINITY, f64::INFINITY),
            action_space: ActionSpace::Box(BoxSpace {
                low: range.iter().map(|r| r[0]).collect(),
                high: range.iter().map(|r| r[1]).collect(),
            }),
            objectives: objectives.iter().map(|s| s.to_string()).collect(),
            ref_point: vec![-100.0; objectives.len()],
            gamma: 0.99,
            max_episode_steps: None,
            clips_actions: true,
        };
        Ok(Locomotion {
            ctrl: vec![0.0; sim.nu()],
            spec,
            sim,
            rng: seeding::unseeded(),
            active: false,
        })
    }

    fn check_obs(&self, obs: &[f64]) -> Result<(), EnvError> {
        check_len(
            &self.spec.id,
            "observation buffer",
            obs.len(),
            self.spec.obs_dim(),
        )
    }

    /// Starts an episode from `qpos`, `qvel` (Gymnasium's `set_state` after
    /// a reset: `mj_resetData`, the state, `mj_forward`); `obs` is only
    /// checked, the env writes it.
    pub(crate) fn set_state(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        obs: &[f64],
    ) -> Result<(), EnvError> {
        check_len(&self.spec.id, "qpos", qpos.len(), self.sim.nq())?;
        check_len(&self.spec.id, "qvel", qvel.len(), self.sim.nv())?;
        self.check_obs(obs)?;
        self.sim.reset_to(qpos, qvel);
        self.active = true;
        Ok(())
    }

    /// Starts an episode from a random state (`reset(seed)`): `noise` of
    /// scale `scale` from the env's stream, reseeded if `seed` is given.
    pub(crate) fn reset(
        &mut self,
        seed: Option<u64>,
        obs: &[f64],
        noise: ResetNoise,
        scale: f64,
    ) -> Result<(), EnvError> {
        self.check_obs(obs)?;
        seeding::reseed(&mut self.rng, seed);
        match noise {
            ResetNoise::Uniform => self.sim.reset_uniform(&mut self.rng, scale),
            ResetNoise::UniformNormal => self.sim.reset_uniform_normal(&mut self.rng, scale),
        }
        self.active = true;
        Ok(())
    }

    /// The checks of a step: an episode is running, the action fits the box
    /// (clipped into the control), the buffers have the spec's lengths.
    /// Returns the action as given, which the control costs are of.
    pub(crate) fn begin_step<'a>(
        &mut self,
        action: Action<'a>,
        obs: &[f64],
        reward: &[f64],
    ) -> Result<&'a [f64], EnvError> {
        let id = &self.spec.id;
        if !self.active {
            return Err(EnvError::NeedsReset { env: id.clone() });
        }
        let ActionSpace::Box(space) = &self.spec.action_space else {
            unreachable!("a locomotion env's action space is a box")
        };
        clip_continuous(id, action, space, &mut self.ctrl)?;
        let Action::Continuous(raw) = action else {
            unreachable!("clip_continuous accepts continuous actions only")
        };
        check_len(id, "observation buffer", obs.len(), self.spec.obs_dim())?;
        check_len(id, "reward buffer", reward.len(), self.spec.reward_dim())?;
        Ok(raw)
    }

    /// `do_simulation` with the clipped action (MuJoCo's `ctrlrange`
    /// clamping would give the same control).
    pub(crate) fn simulate(&mut self) {
        self.sim.step(&self.ctrl);
    }

    /// Ends the step: an unhealthy state terminates if the env says so, and
    /// then the next step needs a reset.
    pub(crate) fn end_step(&mut self, healthy: bool, terminate_when_unhealthy: bool) -> StepInfo {
        let terminated = !healthy && terminate_when_unhealthy;
        self.active = !terminated;
        StepInfo {
            terminated,
            truncated: false,
        }
    }
}

/// `np.clip(x, lo, hi)` = `minimum(maximum(x, lo), hi)`: NaN passes through.
pub(crate) fn np_clip(x: f64, lo: f64, hi: f64) -> f64 {
    let at_least = if x < lo { lo } else { x };
    if at_least > hi { hi } else { at_least }
}

/// The option `frame_skip` (a positive integer), `default` if absent.
pub(crate) fn take_frame_skip(
    options: &mut EnvOptions,
    id: &str,
    default: usize,
) -> Result<usize, EnvError> {
    Ok(options
        .take(id, "frame_skip", |v| {
            v.parse::<usize>().ok().filter(|&n| n > 0)
        })?
        .unwrap_or(default))
}

/// A range option `key` (`lo,hi`, see [`parse_range`]), `default` if absent.
pub(crate) fn take_range(
    options: &mut EnvOptions,
    id: &str,
    key: &str,
    default: (f64, f64),
) -> Result<(f64, f64), EnvError> {
    Ok(options.take(id, key, parse_range)?.unwrap_or(default))
}

/// A range option, `lo,hi` (brackets allowed, as Python prints a tuple),
/// `inf` spelled out.
fn parse_range(v: &str) -> Option<(f64, f64)> {
    let inner = v.trim_matches(|c| matches!(c, '(' | ')' | '[' | ']'));
    let (lo, hi) = inner.split_once(',')?;
    let (lo, hi) = (
        lo.trim().parse::<f64>().ok()?,
        hi.trim().parse::<f64>().ok()?,
    );
    (!lo.is_nan() && !hi.is_nan()).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_as_python_prints_them() {
        assert_eq!(parse_range("(0.7, inf)"), Some((0.7, f64::INFINITY)));
        assert_eq!(parse_range("[-inf,10]"), Some((f64::NEG_INFINITY, 10.0)));
        assert_eq!(parse_range("0.7"), None);
        assert_eq!(parse_range("nan,1"), None);
    }

    #[test]
    fn clip_is_numpys() {
        assert_eq!(np_clip(-2.0, -1.0, 1.0), -1.0);
        assert_eq!(np_clip(2.0, -1.0, 1.0), 1.0);
        assert_eq!(np_clip(0.5, -1.0, 1.0), 0.5);
        assert!(np_clip(f64::NAN, -1.0, 1.0).is_nan());
        // lo > hi: NumPy's minimum(maximum(x, lo), hi) is hi.
        assert_eq!(np_clip(0.0, 1.0, -1.0), -1.0);
    }
}

//! Policy evaluation: roll a preference-conditioned policy out for a set of
//! preferences, build the front of its returns and compute every metric.
//!
//! * [`PreferencePolicy`] — what is evaluated (implemented for
//!   [`d3po_infer::Policy`]).
//! * [`Protocol`] — the paper's (App. I) or the authors' code's evaluation
//!   settings, recorded in the report.
//! * [`evaluate`] / [`evaluate_protocol`] → [`EvalReport`] (JSON via serde).
//! * [`CheckedModel`] — a model file checked against its environment.

mod model;
mod protocol;
mod rollout;

pub use model::CheckedModel;
pub use protocol::{Protocol, ProtocolName};
pub use rollout::{
    EvalReport, EvaluationStopped, episode_seed, evaluate, evaluate_protocol, evaluate_threads,
    evaluate_until, step_cap,
};

use d3po_infer::limits::{MAX_ACTION_DIM, MAX_INPUT_DIM, MAX_PREF_DIM};

/// A policy conditioned on a preference ω. `act` must be deterministic for
/// evaluation (the mean action, or the argmax for discrete actions).
pub trait PreferencePolicy {
    /// Writes the action for `obs` under preference `pref` into `action`
    /// (the action dimension, or one slot holding the index as `f64` for a
    /// discrete action space).
    fn act(&mut self, obs: &[f64], pref: &[f64], action: &mut [f64]) -> anyhow::Result<()>;
}

/// Converts to `f32` for the network (the model computes in `f32`), calls
/// the deterministic [`d3po_infer::Policy::act`] and converts back.
impl PreferencePolicy for d3po_infer::Policy<'_> {
    fn act(&mut self, obs: &[f64], pref: &[f64], action: &mut [f64]) -> anyhow::Result<()> {
        let (n_obs, n_pref, n_act) = (self.obs_dim(), self.pref_dim(), self.action_len());
        anyhow::ensure!(
            obs.len() == n_obs && n_obs <= MAX_INPUT_DIM,
            "policy expects {n_obs} observation values, got {}",
            obs.len()
        );
        anyhow::ensure!(
            pref.len() == n_pref && n_pref <= MAX_PREF_DIM,
            "policy expects a preference of {n_pref} values, got {}",
            pref.len()
        );
        anyhow::ensure!(
            action.len() == n_act && n_act <= MAX_ACTION_DIM,
            "policy writes {n_act} action values, buffer has {}",
            action.len()
        );
        let mut obs32 = [0f32; MAX_INPUT_DIM];
        let mut pref32 = [0f32; MAX_PREF_DIM];
        let mut act32 = [0f32; MAX_ACTION_DIM];
        obs32.iter_mut().zip(obs).for_each(|(d, s)| *d = *s as f32);
        pref32
            .iter_mut()
            .zip(pref)
            .for_each(|(d, s)| *d = *s as f32);
        d3po_infer::Policy::act(
            self,
            &obs32[..n_obs],
            &pref32[..n_pref],
            &mut act32[..n_act],
        )
        .map_err(|e| anyhow::anyhow!("policy: {e}"))?;
        action
            .iter_mut()
            .zip(&act32)
            .for_each(|(d, s)| *d = f64::from(*s));
        Ok(())
    }
}

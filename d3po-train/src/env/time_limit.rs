//! The episode limit the registry puts around an environment, like
//! Gymnasium's `TimeLimit` wrapper that `make` adds for an id registered
//! with `max_episode_steps`.

use super::{Action, EnvError, EnvSpec, MoEnv, StepInfo};

/// Truncates episodes after `limit` steps.
///
/// The `limit`-th step of an episode reports `truncated = true`, whatever the
/// inner env says; `terminated` is passed through, so both can be true (as in
/// Gymnasium). The wrapper's spec is the inner spec with
/// `max_episode_steps = Some(limit)`. Stepping after the episode ended, by
/// either flag, is [`EnvError::NeedsReset`].
pub struct TimeLimit {
    inner: Box<dyn MoEnv>,
    spec: EnvSpec,
    limit: usize,
    elapsed: usize,
    active: bool,
}

impl TimeLimit {
    /// Wraps `inner` with a limit of `limit` steps (≥ 1).
    pub fn new(inner: Box<dyn MoEnv>, limit: usize) -> Result<Self, EnvError> {
        let mut spec = inner.spec().clone();
        if limit == 0 {
            return Err(EnvError::BadOption {
                env: spec.id,
                message: "max_episode_steps=0: must be at least 1".into(),
            });
        }
        spec.max_episode_steps = Some(limit);
        Ok(TimeLimit {
            inner,
            spec,
            limit,
            elapsed: 0,
            active: false,
        })
    }

    /// Steps taken in the current episode.
    pub fn elapsed(&self) -> usize {
        self.elapsed
    }
}

impl MoEnv for TimeLimit {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.inner.reset(seed, obs)?;
        self.elapsed = 0;
        self.active = true;
        Ok(())
    }

    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError> {
        if !self.active {
            return Err(EnvError::NeedsReset {
                env: self.spec.id.clone(),
            });
        }
        // A rejected action is not a step: the count only moves on success.
        let mut info = self.inner.step(action, obs, reward)?;
        self.elapsed += 1;
        if self.elapsed >= self.limit {
            info.truncated = true;
        }
        self.active = !info.done();
        Ok(info)
    }

    fn known_front(&self, gamma: f64) -> Option<Vec<Vec<f64>>> {
        self.inner.known_front(gamma)
    }
}

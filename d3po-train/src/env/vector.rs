//! N environments stepped together with same-step auto-reset and episode
//! statistics (MO-Gymnasium's `MOSyncVectorEnv` + `MORecordEpisodeStatistics`).
//!
//! Auto-reset happens in the step that ends an episode (Gymnasium's
//! "same-step" mode): the batch then holds the *reset* observation for that
//! env, and the observation the episode ended on is kept in
//! [`VectorEnv::final_obs`] so a trainer can bootstrap a truncated episode.
//! Buffers are allocated once; a step on one thread allocates nothing (on
//! several, two vectors of one entry per thread).
//!
//! Native envs can be stepped on worker threads ([`VectorEnv::set_threads`]):
//! the envs are split into as many contiguous groups as there are threads,
//! each group stepped in env order, each env writing only its own slots, so
//! the batch is the same bits whatever the thread count (an env's step
//! depends on nothing but its own state and action).

use rayon::prelude::*;

use super::gym::{GymPool, StepBuffers};
use super::{Action, ActionSpace, EnvError, EnvOptions, EnvSpec, MoEnv, registry};

/// The actions of one batch step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BatchActions<'a> {
    /// One index per env.
    Discrete(&'a [usize]),
    /// `num_envs × action_dim` values, env-major.
    Continuous(&'a [f64]),
}

/// Statistics of an episode that ended in the last step (MO-Gymnasium's
/// `info["episode"]`: `r`, `dr`, `l`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeStats<'a> {
    /// Which env.
    pub env: usize,
    /// Undiscounted return vector `Σ_t r_t`.
    pub ret: &'a [f64],
    /// Discounted return vector `Σ_t γ^t r_t` (t from 0), γ of the vector env.
    pub disc_ret: &'a [f64],
    /// Episode length in steps.
    pub len: usize,
}

/// Who simulates the envs.
enum Backend {
    /// Native envs, stepped in turn on this thread or, with a pool, in
    /// groups on its threads.
    Native {
        envs: Vec<Box<dyn MoEnv>>,
        pool: Option<rayon::ThreadPool>,
        choice: Choice,
    },
    /// Python workers ([`gym`]), stepped in parallel; they auto-reset.
    Gym(Box<GymPool>),
}

/// Whether a pool's threads step the envs: handing a batch step to the
/// threads and back costs ≈ 20 µs (measured on building-9d: 7 µs a batch step
/// on this thread, 25 µs on a pool of 2), more than a cheap env's whole step
/// and far less than a MuJoCo one's (Hopper, 4 envs: ≈ 290 µs). So the first
/// [`CALIBRATION_STEPS`] batch steps run on this thread and are timed; the
/// pool takes over when they averaged at least [`POOL_PAYS_FROM`]. It rests
/// on a timing, so it may differ between runs; the batch it computes does not.
#[derive(Clone, Copy, Debug)]
enum Choice {
    /// Batch steps timed on this thread so far, and their total time.
    Measuring {
        steps: u32,
        spent: std::time::Duration,
    },
    Serial,
    Pooled,
}

impl Default for Choice {
    fn default() -> Self {
        Choice::Measuring {
            steps: 0,
            spent: std::time::Duration::ZERO,
        }
    }
}

/// Batch steps timed on this thread before [`Choice`] settles.
const CALIBRATION_STEPS: u32 = 32;

/// The mean batch step on this thread from which the pool is used.
const POOL_PAYS_FROM: std::time::Duration = std::time::Duration::from_micros(60);

/// A batch of environments with the same spec.
pub struct VectorEnv {
    envs: Backend,
    num_envs: usize,
    spec: EnvSpec,
    gamma: f64,
    obs_dim: usize,
    reward_dim: usize,
    obs: Vec<f64>,
    final_obs: Vec<f64>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    // Running episode accumulators, per env.
    run_return: Vec<f64>,
    run_disc_return: Vec<f64>,
    run_discount: Vec<f64>,
    run_len: Vec<usize>,
    // Statistics of the episode each env finished in the last step.
    last_return: Vec<f64>,
    last_disc_return: Vec<f64>,
    last_len: Vec<usize>,
    episodes: u64,
    ready: bool,
}

impl VectorEnv {
    /// Wraps `envs` (at least one, all with the same spaces and objectives);
    /// `gamma` in `[0, 1]` discounts the episode statistics.
    pub fn new(envs: Vec<Box<dyn MoEnv>>, gamma: f64) -> Result<Self, EnvError> {
        let Some(first) = envs.first() else {
            return Err(EnvError::Other("vector env needs at least one env".into()));
        };
        let spec = first.spec().clone();
        for (i, e) in envs.iter().enumerate() {
            let s = e.spec();
            if s.obs_space != spec.obs_space
                || s.action_space != spec.action_space
                || s.objectives != spec.objectives
            {
                return Err(EnvError::Other(format!(
                    "vector env: env {i} ({}) does not match env 0 ({})",
                    s.id, spec.id
                )));
            }
        }
        let n = envs.len();
        Self::with_backend(
            Backend::Native {
                envs,
                pool: None,
                choice: Choice::default(),
            },
            n,
            spec,
            gamma,
        )
    }

    fn with_backend(envs: Backend, n: usize, spec: EnvSpec, gamma: f64) -> Result<Self, EnvError> {
        if !(0.0..=1.0).contains(&gamma) {
            return Err(EnvError::BadOption {
                env: spec.id,
                message: format!("gamma={gamma}: must be in [0, 1]"),
            });
        }
        let (od, rd) = (spec.obs_dim(), spec.reward_dim());
        Ok(VectorEnv {
            envs,
            num_envs: n,
            gamma,
            obs_dim: od,
            reward_dim: rd,
            obs: vec![0.0; n * od],
            final_obs: vec![0.0; n * od],
            rewards: vec![0.0; n * rd],
            terminated: vec![false; n],
            truncated: vec![false; n],
            run_return: vec![0.0; n * rd],
            run_disc_return: vec![0.0; n * rd],
            run_discount: vec![1.0; n],
            run_len: vec![0; n],
            last_return: vec![0.0; n * rd],
            last_disc_return: vec![0.0; n * rd],
            last_len: vec![0; n],
            episodes: 0,
            ready: false,
            spec,
        })
    }

    /// `n` copies of registry env `id`, each built with `options`. Python
    /// ids ([`registry::python_id`]) get one pool of workers for all `n`.
    pub fn make(id: &str, options: &EnvOptions, n: usize, gamma: f64) -> Result<Self, EnvError> {
        if let Some(python_id) = registry::python_id(id) {
            let pool = GymPool::spawn(python_id, options.clone(), n, true)
                .map_err(|e| registry::bridge_error(id, e))?;
            let spec = pool.spec().clone();
            return Self::with_backend(Backend::Gym(Box::new(pool)), n, spec, gamma);
        }
        let envs = (0..n)
            .map(|_| registry::make(id, options.clone()))
            .collect::<Result<Vec<_>, _>>()?;
        VectorEnv::new(envs, gamma)
    }

    /// Steps native envs on `threads` worker threads (at most one per env;
    /// 1 = on the calling thread). The batch does not depend on it. Python
    /// workers are separate processes already: for them this does nothing.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), EnvError> {
        if let Backend::Native { pool, choice, .. } = &mut self.envs {
            *choice = Choice::default();
            let threads = threads.clamp(1, self.num_envs);
            *pool = if threads == 1 {
                None
            } else {
                let built = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("d3po-env-{i}"))
                    .build()
                    .map_err(|e| EnvError::Other(format!("starting {threads} env threads: {e}")))?;
                Some(built)
            };
        }
        Ok(())
    }

    /// Threads that step the envs (1 for Python workers: they are processes).
    pub fn threads(&self) -> usize {
        match &self.envs {
            Backend::Native { pool: Some(p), .. } => p.current_num_threads(),
            _ => 1,
        }
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Process ids of the Python workers (empty for native envs).
    pub fn worker_pids(&self) -> Vec<u32> {
        match &self.envs {
            Backend::Native { .. } => Vec::new(),
            Backend::Gym(pool) => pool.worker_pids(),
        }
    }

    /// The common spec (of env 0).
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The discount of the episode statistics.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Resets every env: env `i` with `seed + i` (wrapping), or all with
    /// `None`. Returns the observations, `num_envs × obs_dim`.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<&[f64], EnvError> {
        self.ready = false;
        let od = self.obs_dim;
        let seed_of = |i: usize| seed.map(|s| s.wrapping_add(i as u64));
        match &mut self.envs {
            Backend::Native { envs, .. } => {
                for (i, env) in envs.iter_mut().enumerate() {
                    env.reset(seed_of(i), &mut self.obs[i * od..(i + 1) * od])?;
                }
            }
            Backend::Gym(pool) => {
                let seeds: Vec<_> = (0..self.num_envs).map(seed_of).collect();
                pool.reset(&seeds, &mut self.obs)?;
            }
        }
        self.run_return.fill(0.0);
        self.run_disc_return.fill(0.0);
        self.run_discount.fill(1.0);
        self.run_len.fill(0);
        self.terminated.fill(false);
        self.truncated.fill(false);
        self.ready = true;
        Ok(&self.obs)
    }

    /// Rejects a batch that does not fit before any env moves, so a bad
    /// action leaves every env where it was.
    fn check_actions(&self, actions: BatchActions<'_>) -> Result<(), EnvError> {
        let n = self.num_envs;
        let bad = |message: String| EnvError::BadAction {
            env: self.spec.id.clone(),
            message,
        };
        match (actions, &self.spec.action_space) {
            (BatchActions::Discrete(a), ActionSpace::Discrete { n: k }) => {
                if a.len() != n {
                    return Err(bad(format!("{} actions for {n} envs", a.len())));
                }
                if let Some((i, &x)) = a.iter().enumerate().find(|(_, x)| **x >= *k) {
                    return Err(bad(format!("env {i}: action {x} is out of range 0..{k}")));
                }
            }
            (BatchActions::Continuous(v), ActionSpace::Box(b)) => {
                if v.len() != n * b.dim() {
                    return Err(bad(format!(
                        "{} action values for {n} envs × {} dimensions",
                        v.len(),
                        b.dim()
                    )));
                }
                if let Some(k) = v.iter().position(|x| x.is_nan()) {
                    return Err(bad(format!("env {}: action component is NaN", k / b.dim())));
                }
            }
            (BatchActions::Discrete(_), ActionSpace::Box(_)) => {
                return Err(bad("continuous action space, got discrete actions".into()));
            }
            (BatchActions::Continuous(_), ActionSpace::Discrete { .. }) => {
                return Err(bad("discrete action space, got continuous actions".into()));
            }
        }
        Ok(())
    }

    /// Steps every env once. An env whose episode ends is reset at once
    /// (seed `None`, continuing its stream); see [`VectorEnv::final_obs`]
    /// and [`VectorEnv::finished`]. Errors: `NeedsReset` before `reset`,
    /// `BadAction` for a batch that does not fit (nothing moved). Any other
    /// error leaves the batch half-stepped and requires `reset`.
    pub fn step(&mut self, actions: BatchActions<'_>) -> Result<(), EnvError> {
        if !self.ready {
            return Err(EnvError::NeedsReset {
                env: self.spec.id.clone(),
            });
        }
        self.check_actions(actions)?;
        self.ready = false;
        let (od, rd) = (self.obs_dim, self.reward_dim);
        let act_dim = self.spec.action_space.len();
        match &mut self.envs {
            Backend::Native { envs, pool, choice } => {
                // On the pool or not: see [`Choice`].
                if let Choice::Measuring { steps, spent } = *choice
                    && steps >= CALIBRATION_STEPS
                {
                    *choice = if spent >= POOL_PAYS_FROM * steps {
                        Choice::Pooled
                    } else {
                        Choice::Serial
                    };
                }
                let pooled = match (*choice, &pool) {
                    (Choice::Pooled, Some(p)) => Some(p),
                    _ => None,
                };
                let started = std::time::Instant::now();
                let mut group = Group {
                    first: 0,
                    envs,
                    obs: &mut self.obs,
                    rewards: &mut self.rewards,
                    final_obs: &mut self.final_obs,
                    terminated: &mut self.terminated,
                    truncated: &mut self.truncated,
                };
                match pooled {
                    None => group.step(actions, (od, rd, act_dim))?,
                    Some(pool) => {
                        let per = self.num_envs.div_ceil(pool.current_num_threads());
                        let groups = group.split(per, (od, rd));
                        // A group stops at its own first error; the one
                        // reported is the lowest env's, as on one thread.
                        let errors: Vec<Result<(), EnvError>> = pool.install(|| {
                            groups
                                .into_par_iter()
                                .map(|mut g| g.step(actions, (od, rd, act_dim)))
                                .collect()
                        });
                        errors.into_iter().collect::<Result<(), EnvError>>()?;
                    }
                }
                if let (Choice::Measuring { steps, spent }, Some(_)) = (choice, pool) {
                    *steps += 1;
                    *spent += started.elapsed();
                }
            }
            Backend::Gym(pool) => pool.step(
                actions,
                StepBuffers {
                    obs: &mut self.obs,
                    rewards: &mut self.rewards,
                    terminated: &mut self.terminated,
                    truncated: &mut self.truncated,
                    final_obs: &mut self.final_obs,
                },
            )?,
        }

        // Episode statistics (MORecordEpisodeStatistics).
        for i in 0..self.num_envs {
            let reward = &self.rewards[i * rd..(i + 1) * rd];
            let discount = self.run_discount[i];
            let ret = &mut self.run_return[i * rd..(i + 1) * rd];
            let disc = &mut self.run_disc_return[i * rd..(i + 1) * rd];
            for ((r, d), &x) in ret.iter_mut().zip(disc.iter_mut()).zip(reward.iter()) {
                *r += x;
                *d += discount * x;
            }
            self.run_discount[i] = discount * self.gamma;
            self.run_len[i] += 1;

            if self.terminated[i] || self.truncated[i] {
                self.last_return[i * rd..(i + 1) * rd].copy_from_slice(ret);
                self.last_disc_return[i * rd..(i + 1) * rd].copy_from_slice(disc);
                self.last_len[i] = self.run_len[i];
                self.episodes += 1;
                ret.fill(0.0);
                disc.fill(0.0);
                self.run_discount[i] = 1.0;
                self.run_len[i] = 0;
            }
        }
        self.ready = true;
        Ok(())
    }

    /// Observations after the last step or reset, `num_envs × obs_dim`
    /// (reset observations for envs whose episode just ended).
    pub fn obs(&self) -> &[f64] {
        &self.obs
    }

    /// Rewards of the last step, `num_envs × reward_dim`.
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// `terminated` flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// `truncated` flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Env `i`'s episode ended in the last step.
    pub fn done(&self, i: usize) -> bool {
        self.terminated[i] || self.truncated[i]
    }

    /// The observation env `i`'s episode ended on, if it ended in the last step.
    pub fn final_obs(&self, i: usize) -> Option<&[f64]> {
        let od = self.obs_dim;
        self.done(i).then(|| &self.final_obs[i * od..(i + 1) * od])
    }

    /// Statistics of the episodes that ended in the last step, by env index.
    pub fn finished(&self) -> impl Iterator<Item = EpisodeStats<'_>> {
        let rd = self.reward_dim;
        (0..self.num_envs)
            .filter(|&i| self.done(i))
            .map(move |i| EpisodeStats {
                env: i,
                ret: &self.last_return[i * rd..(i + 1) * rd],
                disc_ret: &self.last_disc_return[i * rd..(i + 1) * rd],
                len: self.last_len[i],
            })
    }

    /// Episodes finished since construction.
    pub fn episodes_finished(&self) -> u64 {
        self.episodes
    }
}

/// Consecutive native envs from `first` on, with their slots of the batch.
struct Group<'a> {
    first: usize,
    envs: &'a mut [Box<dyn MoEnv>],
    obs: &'a mut [f64],
    rewards: &'a mut [f64],
    final_obs: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
}

impl<'a> Group<'a> {
    /// Cuts the group into groups of `per` envs (the last may be shorter).
    fn split(self, per: usize, (od, rd): (usize, usize)) -> Vec<Group<'a>> {
        let mut out = Vec::new();
        let mut rest = self;
        while rest.envs.len() > per {
            let (envs, envs_b) = rest.envs.split_at_mut(per);
            let (obs, obs_b) = rest.obs.split_at_mut(per * od);
            let (rewards, rewards_b) = rest.rewards.split_at_mut(per * rd);
            let (final_obs, final_b) = rest.final_obs.split_at_mut(per * od);
            let (terminated, term_b) = rest.terminated.split_at_mut(per);
            let (truncated, trunc_b) = rest.truncated.split_at_mut(per);
            out.push(Group {
                first: rest.first,
                envs,
                obs,
                rewards,
                final_obs,
                terminated,
                truncated,
            });
            rest = Group {
                first: rest.first + per,
                envs: envs_b,
                obs: obs_b,
                rewards: rewards_b,
                final_obs: final_b,
                terminated: term_b,
                truncated: trunc_b,
            };
        }
        out.push(rest);
        out
    }

    /// Steps the group's envs in order, resetting those whose episode ends.
    fn step(
        &mut self,
        actions: BatchActions<'_>,
        (od, rd, act_dim): (usize, usize, usize),
    ) -> Result<(), EnvError> {
        for (j, env) in self.envs.iter_mut().enumerate() {
            let i = self.first + j;
            let action = match actions {
                BatchActions::Discrete(a) => Action::Discrete(a[i]),
                BatchActions::Continuous(v) => {
                    Action::Continuous(&v[i * act_dim..(i + 1) * act_dim])
                }
            };
            let obs = &mut self.obs[j * od..(j + 1) * od];
            let reward = &mut self.rewards[j * rd..(j + 1) * rd];
            let info = env.step(action, obs, reward)?;
            self.terminated[j] = info.terminated;
            self.truncated[j] = info.truncated;
            if info.done() {
                self.final_obs[j * od..(j + 1) * od].copy_from_slice(obs);
                env.reset(None, obs)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every slot of the batch after each of `steps` random batch steps.
    fn trace(id: &str, n: usize, threads: usize, choice: Choice, steps: usize) -> Vec<u64> {
        let mut v = VectorEnv::make(id, &EnvOptions::default(), n, 0.99).unwrap();
        v.set_threads(threads).unwrap();
        if let Backend::Native { choice: c, .. } = &mut v.envs {
            *c = choice;
        }
        v.reset(Some(5)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut out = Vec::new();
        for _ in 0..steps {
            match v.spec().action_space.clone() {
                ActionSpace::Discrete { n: k } => {
                    let a: Vec<usize> = (0..n).map(|_| rng.random_range(0..k)).collect();
                    v.step(BatchActions::Discrete(&a)).unwrap();
                }
                ActionSpace::Box(b) => {
                    let a: Vec<f64> = (0..n * b.dim())
                        .map(|_| rng.random_range(-1.0..1.0))
                        .collect();
                    v.step(BatchActions::Continuous(&a)).unwrap();
                }
            }
            let bits = v.obs().iter().chain(v.rewards()).map(|x| x.to_bits());
            out.extend(bits);
            for i in 0..n {
                out.push(u64::from(v.terminated()[i]) | u64::from(v.truncated()[i]) << 1);
                if let Some(f) = v.final_obs(i) {
                    out.extend(f.iter().map(|x| x.to_bits()));
                }
            }
        }
        out
    }

    #[test]
    fn the_pool_steps_the_same_bits_as_this_thread() {
        // Short episodes (many auto-resets inside the groups) and groups of
        // unequal size (5 envs over 2 and 3 threads).
        let mut ids = vec![
            "deep-sea-treasure-v0",
            "mo-mountaincar-v0",
            "minecart-v0",
            "building-9d",
        ];
        if cfg!(feature = "mujoco") {
            ids.push("mo-hopper-2obj-v5");
        }
        for id in ids {
            let serial = trace(id, 5, 1, Choice::Serial, 400);
            for threads in [2, 3] {
                assert!(
                    serial == trace(id, 5, threads, Choice::Pooled, 400),
                    "{id}, {threads} threads"
                );
            }
        }
    }

    #[test]
    fn calibration_settles_on_one_way() {
        let mut v =
            VectorEnv::make("deep-sea-treasure-v0", &EnvOptions::default(), 4, 0.99).unwrap();
        v.set_threads(2).unwrap();
        assert_eq!(v.threads(), 2);
        v.reset(Some(0)).unwrap();
        for _ in 0..CALIBRATION_STEPS + 1 {
            v.step(BatchActions::Discrete(&[0, 1, 2, 3])).unwrap();
        }
        let Backend::Native { choice, .. } = &v.envs else {
            panic!("a native env")
        };
        assert!(!matches!(choice, Choice::Measuring { .. }), "{choice:?}");
    }
}

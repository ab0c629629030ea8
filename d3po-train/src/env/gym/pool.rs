//! A pool of Python workers hosting `num_envs` copies of one Gymnasium env,
//! stepped together: every worker gets its actions first, then every answer
//! is read, so the workers simulate in parallel (one process per core).

use std::time::Duration;

use super::process::{Worker, WorkerFault, python_path};
use super::protocol::{Hello, Shape, read_f64s};
use super::python::{self, SETUP_HINT};
use crate::env::{BatchActions, EnvError, EnvOptions, EnvSpec};

/// Bridge settings taken from the env options (the rest go to `gym.make`).
#[derive(Clone, Debug)]
pub struct BridgeOptions {
    /// Worker processes (default: one per core, at most one per env).
    pub workers: Option<usize>,
    /// Deadline for one step of all of a worker's envs (`bridge_timeout`, seconds).
    pub timeout: Duration,
    /// Deadline for start-up: imports and `gym.make` (`bridge_start_timeout`).
    pub start_timeout: Duration,
    /// How long the trainer spins on a worker's pipe before blocking
    /// (`bridge_spin_us`; absent: see [`GymPool::spawn`]).
    pub spin: Option<Duration>,
    /// How long a worker spins waiting for the next request (`bridge_worker_spin_us`).
    pub worker_spin: Option<Duration>,
    /// `max_episode_steps` for `gym.make` (`none`: no limit; absent: the registered one).
    pub max_episode_steps: Option<Option<usize>>,
    /// Remaining `key=value` pairs, passed to `gym.make` as keyword arguments.
    pub kwargs: serde_json::Map<String, serde_json::Value>,
}

/// Most Python worker processes one vector env may start (one per core is
/// the default).
pub const MAX_BRIDGE_WORKERS: usize = 256;

impl BridgeOptions {
    /// Splits `options` for env `id`.
    pub fn from_options(id: &str, mut options: EnvOptions) -> Result<Self, EnvError> {
        let workers = options.take(id, "bridge_workers", |v| {
            v.parse::<usize>().ok().filter(|&n| n > 0)
        })?;
        if let Some(n) = workers.filter(|&n| n > MAX_BRIDGE_WORKERS) {
            return Err(EnvError::BadOption {
                env: id.to_string(),
                message: format!(
                    "bridge_workers={n} is above the limit of {MAX_BRIDGE_WORKERS} worker processes"
                ),
            });
        }
        let secs = |v: &str| v.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0);
        let timeout = options.take(id, "bridge_timeout", secs)?.unwrap_or(10.0);
        let start = options
            .take(id, "bridge_start_timeout", secs)?
            .unwrap_or(60.0);
        let micros = |v: &str| {
            v.parse::<u64>()
                .ok()
                .filter(|&us| us <= 1_000_000)
                .map(Duration::from_micros)
        };
        let spin = options.take(id, "bridge_spin_us", micros)?;
        let worker_spin = options.take(id, "bridge_worker_spin_us", micros)?;
        let max_episode_steps = options.take(id, "max_episode_steps", |v| match v {
            "none" => Some(None),
            _ => v.parse::<usize>().ok().filter(|&n| n > 0).map(Some),
        })?;
        let kwargs = options
            .into_pairs()
            .into_iter()
            .map(|(k, v)| {
                // Numbers, booleans and JSON literals keep their type; the rest is a string.
                let value = serde_json::from_str(&v).unwrap_or(serde_json::Value::String(v));
                (k, value)
            })
            .collect();
        Ok(BridgeOptions {
            workers,
            timeout: Duration::from_secs_f64(timeout),
            start_timeout: Duration::from_secs_f64(start),
            spin,
            worker_spin,
            max_episode_steps,
            kwargs,
        })
    }
}

/// `num_envs` Python envs in worker processes.
pub struct GymPool {
    /// (worker, number of envs it hosts), envs numbered contiguously.
    workers: Vec<(Worker, usize)>,
    spec: EnvSpec,
    shape: Shape,
    versions: serde_json::Map<String, serde_json::Value>,
    frame: Vec<u8>,
    answer: Vec<u8>,
}

/// A worker's failure as an error; at start-up `python` names the
/// interpreter, so that a missing package says where it is missing.
fn fault(
    id: &str,
    worker: usize,
    what: &str,
    f: WorkerFault,
    python: Option<&python::Python>,
) -> EnvError {
    EnvError::Other(match f {
        WorkerFault::Python(tb) => {
            if tb.lines().rev().any(|l| l.contains("UNKNOWN_ID ")) {
                return no_python_env(id, "Gymnasium / MO-Gymnasium do not register it".into());
            } else if let Some(line) = tb.lines().rev().find(|l| l.contains("UNKNOWN_MODULE ")) {
                let why = line.split_once("UNKNOWN_MODULE ").map_or(line, |(_, w)| w);
                return no_python_env(
                    id,
                    format!(
                        "the module before ':' cannot be imported ({}); put the directory \
                         that holds it on PYTHONPATH",
                        why.trim_end_matches(['"', '\'', ' '])
                    ),
                );
            } else if tb.contains("ModuleNotFoundError") || tb.contains("ImportError") {
                let last = tb.lines().last().unwrap_or_default();
                let what = python.map_or(String::new(), |p| {
                    format!(" in {} (from {})", p.path.display(), p.origin)
                });
                return no_python_env(
                    id,
                    format!(
                        "the Python bridge cannot import what it needs{what} ({last}): install \
                         them into that interpreter (pip install mo-gymnasium==1.3.2 \
                         'gymnasium[mujoco,box2d]==1.4.0'), or {SETUP_HINT}"
                    ),
                );
            } else {
                format!("{id}: Python worker {worker} failed in {what}:\n{tb}")
            }
        }
        WorkerFault::Died(tail) => {
            format!("{id}: Python worker {worker} died during {what}\n{tail}")
        }
        WorkerFault::Timeout(t, stacks) => format!(
            "{id}: Python worker {worker} did not answer {what} within {:.1} s (hung?); \
             raise bridge_timeout=SECONDS if the env is that slow; it was killed. {}",
            t.as_secs_f64(),
            if stacks.is_empty() {
                "It printed no stack when asked (stopped, or stuck outside Python).".to_string()
            } else {
                format!("Where it was (its stderr):\n{stacks}")
            }
        ),
        WorkerFault::Io(e) => format!("{id}: pipe to Python worker {worker} failed in {what}: {e}"),
    })
}

/// The bridge cannot provide `id`: Gymnasium does not have it, or Python
/// cannot run to ask (the registry turns this into "unknown id" for an id
/// that is not native either).
fn no_python_env(id: &str, reason: String) -> EnvError {
    EnvError::NoPythonEnv {
        id: id.to_string(),
        reason,
    }
}

impl GymPool {
    /// Starts the workers for `num_envs` envs of `id`. With `autoreset`, a
    /// worker resets an env in the step that ends its episode and returns the
    /// final observation separately (the vector env's semantics); without,
    /// stepping an ended env is the caller's error (single-env semantics).
    pub fn spawn(
        id: &str,
        options: EnvOptions,
        num_envs: usize,
        autoreset: bool,
    ) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::Other(format!(
                "{id}: zero environments asked for"
            )));
        }
        let opts = BridgeOptions::from_options(id, options)?;
        let python = python::find().map_err(|e| no_python_env(id, e))?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let w = opts.workers.unwrap_or(cores).clamp(1, num_envs);
        let mut kwargs = opts.kwargs.clone();
        if let Some(limit) = opts.max_episode_steps {
            kwargs.insert("max_episode_steps".into(), serde_json::json!(limit));
        }
        let (spin, worker_spin) = spin_budgets(&opts, w, cores);
        let path: Vec<String> = python_path()
            .iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        let mut workers = Vec::with_capacity(w);
        for i in 0..w {
            let k = num_envs / w + usize::from(i < num_envs % w);
            let config = serde_json::json!({
                "id": id, "count": k, "kwargs": kwargs, "autoreset": autoreset,
                "spin_us": worker_spin.as_micros() as u64, "path": path,
            });
            let worker =
                Worker::spawn(&python, &config.to_string(), opts.start_timeout).map_err(|e| {
                    no_python_env(
                        id,
                        format!(
                            "cannot start {} ({}): {e}; {SETUP_HINT}",
                            python.path.display(),
                            python.origin
                        ),
                    )
                })?;
            workers.push((worker, k));
        }
        // Every worker builds its envs in parallel; read the hellos afterwards.
        let mut hello: Option<Hello> = None;
        for (i, (worker, _)) in workers.iter_mut().enumerate() {
            let bytes = worker
                .recv_sized()
                .map_err(|f| fault(id, i, "start-up", f, Some(&python)))?;
            let h: Hello = serde_json::from_slice(&bytes)
                .map_err(|e| EnvError::Other(format!("{id}: bad hello from worker {i}: {e}")))?;
            worker.timeout = opts.timeout;
            worker.spin = spin;
            hello.get_or_insert(h);
        }
        let hello = hello.ok_or_else(|| EnvError::Other(format!("{id}: no worker")))?;
        let spec = hello
            .to_spec(id, hello.max_episode_steps)
            .map_err(EnvError::Other)?;
        let shape = Shape::of(&spec);
        Ok(GymPool {
            workers,
            spec,
            shape,
            versions: hello.versions,
            frame: Vec::new(),
            answer: Vec::new(),
        })
    }

    /// The env's spec.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// Python and package versions the workers run.
    pub fn versions(&self) -> &serde_json::Map<String, serde_json::Value> {
        &self.versions
    }

    /// Total number of envs.
    pub fn num_envs(&self) -> usize {
        self.workers.iter().map(|(_, k)| k).sum()
    }

    /// Process ids of the workers.
    pub fn worker_pids(&self) -> Vec<u32> {
        self.workers.iter().map(|(w, _)| w.pid()).collect()
    }

    /// Resets env `i` with `seeds[i]`; writes `num_envs × obs` observations.
    pub fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [f64]) -> Result<(), EnvError> {
        let od = self.shape.obs;
        let mut first = 0;
        for (i, (worker, k)) in self.workers.iter_mut().enumerate() {
            self.frame.clear();
            self.frame.push(b'R');
            for s in &seeds[first..first + *k] {
                self.frame.push(u8::from(s.is_some()));
                self.frame.extend_from_slice(&s.unwrap_or(0).to_le_bytes());
            }
            worker
                .send(&self.frame)
                .map_err(|f| fault(&self.spec.id, i, "reset", f, None))?;
            first += *k;
        }
        let mut first = 0;
        for (i, (worker, k)) in self.workers.iter_mut().enumerate() {
            self.answer.resize(8 * *k * od, 0);
            worker
                .recv(&mut self.answer)
                .map_err(|f| fault(&self.spec.id, i, "reset", f, None))?;
            read_f64s(&self.answer, &mut obs[first * od..(first + *k) * od]);
            first += *k;
        }
        check_finite(&self.spec.id, "observation", od, obs)
    }

    /// Steps every env. Outputs are `num_envs`-major like
    /// [`crate::env::VectorEnv`]'s buffers; `final_obs` rows are written
    /// for envs that ended (with autoreset).
    pub fn step(
        &mut self,
        actions: BatchActions<'_>,
        out: StepBuffers<'_>,
    ) -> Result<(), EnvError> {
        let Shape {
            obs: od,
            reward: rd,
            action: ad,
            ..
        } = self.shape;
        let mut first = 0;
        for (i, (worker, k)) in self.workers.iter_mut().enumerate() {
            self.frame.clear();
            self.frame.push(b'S');
            match actions {
                BatchActions::Discrete(a) => {
                    for &x in &a[first..first + *k] {
                        self.frame.extend_from_slice(&(x as i64).to_le_bytes());
                    }
                }
                BatchActions::Continuous(v) => {
                    for &x in &v[first * ad..(first + *k) * ad] {
                        self.frame.extend_from_slice(&x.to_le_bytes());
                    }
                }
            }
            worker
                .send(&self.frame)
                .map_err(|f| fault(&self.spec.id, i, "step", f, None))?;
            first += *k;
        }
        let mut first = 0;
        for (i, (worker, k)) in self.workers.iter_mut().enumerate() {
            let k = *k;
            self.answer.resize(self.shape.step_answer_len(k), 0);
            worker
                .recv(&mut self.answer)
                .map_err(|f| fault(&self.spec.id, i, "step", f, None))?;
            let (o, rest) = self.answer.split_at(8 * k * od);
            let (r, rest) = rest.split_at(8 * k * rd);
            let (flags, fin) = rest.split_at(2 * k);
            read_f64s(o, &mut out.obs[first * od..(first + k) * od]);
            read_f64s(r, &mut out.rewards[first * rd..(first + k) * rd]);
            for j in 0..k {
                out.terminated[first + j] = flags[2 * j] != 0;
                out.truncated[first + j] = flags[2 * j + 1] != 0;
            }
            read_f64s(fin, &mut out.final_obs[first * od..(first + k) * od]);
            first += k;
        }
        check_finite(&self.spec.id, "observation", od, out.obs)?;
        check_finite(&self.spec.id, "final observation", od, out.final_obs)?;
        check_finite(&self.spec.id, "reward", rd, out.rewards)
    }
}

/// The trainer's and the workers' spin budgets (module docs of
/// `process.rs` say why they spin). The trainer spins only when a core is
/// left over for it (fewer workers than cores): otherwise its spinning would
/// take CPU from the workers it waits for.
fn spin_budgets(opts: &BridgeOptions, workers: usize, cores: usize) -> (Duration, Duration) {
    let trainer = if workers < cores {
        Duration::from_micros(2000)
    } else {
        Duration::ZERO
    };
    (
        opts.spin.unwrap_or(trainer),
        opts.worker_spin.unwrap_or(Duration::from_micros(5000)),
    )
}

/// Where a batch step writes.
pub struct StepBuffers<'a> {
    pub obs: &'a mut [f64],
    pub rewards: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    pub final_obs: &'a mut [f64],
}

/// NaN or ±∞ from Python is an error naming the env (and the copy).
fn check_finite(id: &str, what: &str, width: usize, values: &[f64]) -> Result<(), EnvError> {
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(p) => Err(EnvError::Other(format!(
            "{id} (env {}) returned a non-finite {what}: component {} is {}",
            p / width.max(1),
            p % width.max(1),
            values[p]
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_values_name_env_and_component() {
        assert!(check_finite("e", "observation", 3, &[0.0, 1.0, 2.0, 3.0]).is_ok());
        let err = check_finite("my-env", "observation", 3, &[0.0, 1.0, 2.0, 3.0, f64::NAN])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("my-env (env 1)") && err.contains("component 1 is NaN"),
            "{err}"
        );
    }

    #[test]
    fn bridge_options_are_split_from_gym_kwargs() {
        let o = EnvOptions::new()
            .with("bridge_workers", 3)
            .with("bridge_timeout", 2.5)
            .with("max_episode_steps", 50)
            .with("forward_reward_weight", 2)
            .with("xml_file", "hopper.xml")
            .with("flag", "true");
        let b = BridgeOptions::from_options("x", o).unwrap();
        assert_eq!(b.workers, Some(3));
        assert_eq!(b.timeout, Duration::from_secs_f64(2.5));
        assert_eq!(b.max_episode_steps, Some(Some(50)));
        assert_eq!(b.kwargs["forward_reward_weight"], serde_json::json!(2));
        assert_eq!(b.kwargs["xml_file"], serde_json::json!("hopper.xml"));
        assert_eq!(b.kwargs["flag"], serde_json::json!(true));
        assert!(
            BridgeOptions::from_options("x", EnvOptions::new().with("bridge_workers", 0)).is_err()
        );
        let too_many =
            BridgeOptions::from_options("x", EnvOptions::new().with("bridge_workers", 257));
        assert!(
            too_many.is_err_and(|e| e.to_string().contains("limit of 256")),
            "257 workers accepted"
        );
        assert!(
            BridgeOptions::from_options("x", EnvOptions::new().with("bridge_timeout", -1)).is_err()
        );
    }

    #[test]
    fn the_trainer_spins_only_with_a_core_to_spare() {
        let none = BridgeOptions::from_options("x", EnvOptions::new()).unwrap();
        let us = Duration::from_micros;
        assert_eq!(spin_budgets(&none, 1, 2), (us(2000), us(5000)));
        assert_eq!(spin_budgets(&none, 2, 2), (us(0), us(5000)));
        assert_eq!(spin_budgets(&none, 4, 2), (us(0), us(5000)));
        let set = BridgeOptions::from_options(
            "x",
            EnvOptions::new()
                .with("bridge_spin_us", 7)
                .with("bridge_worker_spin_us", 0),
        )
        .unwrap();
        assert_eq!(spin_budgets(&set, 2, 2), (us(7), us(0)));
        for bad in ["-1", "1.5", "2000000", "fast"] {
            let o = EnvOptions::new().with("bridge_spin_us", bad);
            assert!(BridgeOptions::from_options("x", o).is_err(), "{bad}");
        }
    }
}

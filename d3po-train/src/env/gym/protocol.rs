//! The frames between the trainer and a worker, and the spec a worker
//! announces.
//!
//! All numbers little-endian. Requests: `R` + per env (u8 has_seed, u64 seed);
//! `S` + per env the action (`f64 × action_dim`, or one `i64` for discrete);
//! `Q` (quit). Answers: a status byte (0 ok, 1 error + u32 length + UTF-8
//! traceback), then for `R` the observations `f64[k × obs]`, for `S`
//! `obs f64[k × obs]`, `reward f64[k × d]`, `flags u8[k × 2]` (terminated,
//! truncated), `final_obs f64[k × obs]` (zeros unless that env just ended).
//! Sizes are fixed by the hello frame, so both sides preallocate.

use serde::Deserialize;

use crate::env::{ActionSpace, BoxSpace, EnvSpec};

/// The worker's hello: its env's spaces, as Gymnasium reports them.
#[derive(Clone, Debug, Deserialize)]
pub struct Hello {
    pub id: String,
    #[serde(deserialize_with = "floats")]
    pub obs_low: Vec<f64>,
    #[serde(deserialize_with = "floats")]
    pub obs_high: Vec<f64>,
    pub action: HelloAction,
    pub reward_dim: usize,
    #[serde(deserialize_with = "floats")]
    pub reward_low: Vec<f64>,
    #[serde(deserialize_with = "floats")]
    pub reward_high: Vec<f64>,
    pub max_episode_steps: Option<usize>,
    pub versions: serde_json::Map<String, serde_json::Value>,
}

/// The action space in the hello.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum HelloAction {
    Discrete {
        n: usize,
    },
    Box {
        #[serde(deserialize_with = "floats")]
        low: Vec<f64>,
        #[serde(deserialize_with = "floats")]
        high: Vec<f64>,
    },
}

/// Numbers, with the worker's `"inf"` / `"-inf"` for the infinities JSON lacks.
fn floats<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Num {
        F(f64),
        S(String),
    }
    Vec::<Num>::deserialize(d)?
        .into_iter()
        .map(|n| match n {
            Num::F(x) => Ok(x),
            Num::S(s) if s == "inf" => Ok(f64::INFINITY),
            Num::S(s) if s == "-inf" => Ok(f64::NEG_INFINITY),
            Num::S(s) => Err(serde::de::Error::custom(format!("not a number: {s}"))),
        })
        .collect()
}

/// Evaluation metadata for Python-side envs: the paper's App. I values for
/// the MuJoCo / Box2D ones.
struct Known {
    id: &'static str,
    objectives: &'static [&'static str],
    ref_point: &'static [f64],
    gamma: f64,
}

const KNOWN: &[Known] = &[
    Known {
        id: "mo-hopper-2obj-v5",
        objectives: &["forward", "height"],
        ref_point: &[-100.0, -100.0],
        gamma: 0.99,
    },
    Known {
        id: "mo-hopper-v5",
        objectives: &["forward", "height", "energy"],
        ref_point: &[-100.0, -100.0, -100.0],
        gamma: 0.99,
    },
    Known {
        id: "mo-ant-2obj-v5",
        objectives: &["x_velocity", "y_velocity"],
        ref_point: &[-100.0, -100.0],
        gamma: 0.99,
    },
    Known {
        id: "mo-ant-v5",
        objectives: &["x_velocity", "y_velocity", "energy"],
        ref_point: &[-100.0, -100.0, -100.0],
        gamma: 0.99,
    },
    Known {
        id: "mo-humanoid-v5",
        objectives: &["forward", "energy"],
        ref_point: &[-100.0, -100.0],
        gamma: 0.99,
    },
    Known {
        id: "mo-lunar-lander-v3",
        objectives: &["landing", "shaping", "main_fuel", "side_fuel"],
        ref_point: &[-101.0, -1001.0, -101.0, -101.0],
        gamma: 0.99,
    },
    Known {
        id: "minecart-v0",
        objectives: &["ore1", "ore2", "fuel"],
        ref_point: &[-1.0, -1.0, -200.0],
        gamma: 0.99,
    },
    // The grid worlds with native twins: the same metadata as the native ones.
    Known {
        id: "deep-sea-treasure-v0",
        objectives: &["treasure", "time_penalty"],
        ref_point: &[0.0, -25.0],
        gamma: 0.99,
    },
    Known {
        id: "fruit-tree-v0",
        objectives: &["protein", "carbs", "fats", "vitamins", "minerals", "water"],
        ref_point: &[0.0; 6],
        gamma: 1.0,
    },
];

/// Objective names of a Python env the paper lists (without starting it).
pub fn known_objectives(id: &str) -> Option<Vec<String>> {
    KNOWN
        .iter()
        .find(|k| k.id == id)
        .map(|k| k.objectives.iter().map(|s| s.to_string()).collect())
}

impl Hello {
    /// Our spec for it. Objective names, reference point and γ come from the
    /// paper's table where the id is listed there; otherwise objectives are
    /// `r0, r1, …`, γ = 1 and the reference point is each reward's lower
    /// bound times the episode limit when both are finite, else 0 (override
    /// with `--ref-point` in `eval`).
    pub fn to_spec(&self, id: &str, limit: Option<usize>) -> Result<EnvSpec, String> {
        let d = self.reward_dim;
        if d == 0 || self.obs_low.len() != self.obs_high.len() || self.obs_low.is_empty() {
            return Err(format!(
                "{id}: worker reported an empty or inconsistent space"
            ));
        }
        let action_space = match &self.action {
            HelloAction::Discrete { n } if *n > 0 => ActionSpace::Discrete { n: *n },
            HelloAction::Box { low, high } if !low.is_empty() && low.len() == high.len() => {
                ActionSpace::Box(BoxSpace {
                    low: low.clone(),
                    high: high.clone(),
                })
            }
            a => return Err(format!("{id}: unusable action space {a:?}")),
        };
        let known = KNOWN.iter().find(|k| k.id == id && k.objectives.len() == d);
        let (objectives, ref_point, gamma) = match known {
            Some(k) => (
                k.objectives.iter().map(|s| s.to_string()).collect(),
                k.ref_point.to_vec(),
                k.gamma,
            ),
            None => {
                let steps = limit.unwrap_or(0) as f64;
                let reference = (0..d)
                    .map(|i| {
                        let low = self.reward_low.get(i).copied().unwrap_or(f64::NEG_INFINITY);
                        let r = low.min(0.0) * steps;
                        if r.is_finite() { r } else { 0.0 }
                    })
                    .collect();
                ((0..d).map(|i| format!("r{i}")).collect(), reference, 1.0)
            }
        };
        Ok(EnvSpec {
            id: id.to_string(),
            obs_space: BoxSpace {
                low: self.obs_low.clone(),
                high: self.obs_high.clone(),
            },
            action_space,
            objectives,
            ref_point,
            gamma,
            max_episode_steps: limit,
            clips_actions: true,
        })
    }
}

/// Byte sizes of one env's part of the frames.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    pub obs: usize,
    pub reward: usize,
    pub action: usize,
    pub discrete: bool,
}

impl Shape {
    pub fn of(spec: &EnvSpec) -> Self {
        Shape {
            obs: spec.obs_dim(),
            reward: spec.reward_dim(),
            action: spec.action_space.len(),
            discrete: matches!(spec.action_space, ActionSpace::Discrete { .. }),
        }
    }

    /// Payload bytes of a step answer for `k` envs.
    pub fn step_answer_len(&self, k: usize) -> usize {
        k * (8 * (2 * self.obs + self.reward) + 2)
    }
}

/// Decodes `k` little-endian f64 from `bytes` into `out`.
pub fn read_f64s(bytes: &[u8], out: &mut [f64]) {
    for (x, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        *x = f64::from_le_bytes(a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hello(id: &str, d: usize) -> Hello {
        Hello {
            id: id.into(),
            obs_low: vec![-1.0; 3],
            obs_high: vec![1.0; 3],
            action: HelloAction::Box {
                low: vec![-1.0; 2],
                high: vec![1.0; 2],
            },
            reward_dim: d,
            reward_low: vec![-2.0; d],
            reward_high: vec![1.0; d],
            max_episode_steps: Some(50),
            versions: Default::default(),
        }
    }

    #[test]
    fn known_ids_take_the_papers_metadata() {
        let s = hello("mo-hopper-2obj-v5", 2)
            .to_spec("mo-hopper-2obj-v5", Some(1000))
            .unwrap();
        assert_eq!(s.ref_point, vec![-100.0, -100.0]);
        assert_eq!(s.gamma, 0.99);
        assert_eq!(s.objectives, vec!["forward", "height"]);
    }

    #[test]
    fn unknown_ids_get_a_bound_times_limit_reference() {
        let s = hello("my-env-v0", 2)
            .to_spec("my-env-v0", Some(50))
            .unwrap();
        assert_eq!(s.ref_point, vec![-100.0, -100.0]);
        assert_eq!(s.objectives, vec!["r0", "r1"]);
        let s = hello("my-env-v0", 2).to_spec("my-env-v0", None).unwrap();
        assert_eq!(s.ref_point, vec![0.0, 0.0]);
    }

    #[test]
    fn empty_spaces_are_rejected() {
        assert!(hello("x", 0).to_spec("x", None).is_err());
    }
}

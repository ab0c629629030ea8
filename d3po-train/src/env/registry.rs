//! Environment ids → constructors, like `gymnasium.make`.
//!
//! Every id is built with the episode limit MO-Gymnasium 1.3.2 registers it
//! with (`max_episode_steps`), applied by [`TimeLimit`]. The option
//! `max_episode_steps=N` overrides it (`none` removes it), as
//! `gymnasium.make(id, max_episode_steps=N)` does; all other options go to
//! the environment, which rejects keys it does not know.
//!
//! Routing: `gym:ID` is the Python env `ID` (the MO-Gymnasium bridge,
//! [`super::gym`]); a plain id is native if a native env has it and Python
//! otherwise. For a plain id that neither has, the error says first that the
//! id is unknown, whether or not Python could run, and then what the bridge
//! said (not registered with Gymnasium, or why it could not ask).
//!
//! The MuJoCo ids (`mo-hopper-v5`, `mo-ant-v5`, `mo-humanoid-v5`, `mo-swimmer-v5`, …) are native: built with the cargo
//! feature `mujoco` they are [`super::mujoco`]'s envs; without it, asking for
//! one is an error that names the feature and `scripts/setup-mujoco.sh` (and
//! `gym:ID`, the Python env, which needs neither).

use super::deep_sea_treasure::{DeepSeaTreasure, DstMap};
use super::fruit_tree::FruitTree;
use super::gym::{self, GymEnv};
use super::minecart::Minecart;
use super::mountain_car::MoMountainCar;
use super::resource_gathering::ResourceGathering;
use super::time_limit::TimeLimit;
use super::{EnvError, EnvOptions, EnvSpec, MoEnv};

type Build = fn(EnvOptions) -> Result<Box<dyn MoEnv>, EnvError>;

/// A registered environment.
struct Entry {
    id: &'static str,
    /// MO-Gymnasium's `max_episode_steps` for this id (None: not registered with one).
    max_episode_steps: Option<usize>,
    build: Build,
}

fn boxed<E: MoEnv + 'static>(env: Result<E, EnvError>) -> Result<Box<dyn MoEnv>, EnvError> {
    env.map(|e| Box::new(e) as Box<dyn MoEnv>)
}

const ENTRIES: &[Entry] = &[
    Entry {
        id: "deep-sea-treasure-v0",
        max_episode_steps: Some(100),
        build: |o| boxed(DeepSeaTreasure::from_options(DstMap::Convex, o)),
    },
    Entry {
        id: "deep-sea-treasure-concave-v0",
        max_episode_steps: Some(100),
        build: |o| boxed(DeepSeaTreasure::from_options(DstMap::Concave, o)),
    },
    Entry {
        id: "fruit-tree-v0",
        max_episode_steps: None,
        build: |o| boxed(FruitTree::from_options(o)),
    },
    Entry {
        id: "resource-gathering-v0",
        max_episode_steps: Some(100),
        build: |o| boxed(ResourceGathering::from_options(o)),
    },
    Entry {
        id: "minecart-v0",
        max_episode_steps: Some(1000),
        build: |o| boxed(Minecart::from_options(false, o)),
    },
    Entry {
        id: "minecart-deterministic-v0",
        max_episode_steps: Some(1000),
        build: |o| boxed(Minecart::from_options(true, o)),
    },
    Entry {
        id: "mo-mountaincar-v0",
        max_episode_steps: Some(200),
        build: |o| boxed(MoMountainCar::from_options(o)),
    },
    Entry {
        // C-MORL's building env ends its own 480-step episodes.
        id: "building-9d",
        max_episode_steps: None,
        build: super::building::make,
    },
    Entry {
        id: "mo-hopper-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::hopper,
    },
    Entry {
        id: "mo-hopper-2obj-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::hopper_2obj,
    },
    Entry {
        id: "mo-ant-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::ant,
    },
    Entry {
        id: "mo-ant-2obj-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::ant_2obj,
    },
    Entry {
        id: "mo-humanoid-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::humanoid,
    },
    Entry {
        id: "mo-swimmer-v5",
        max_episode_steps: Some(1000),
        build: mujoco_builds::swimmer,
    },
];

/// The MuJoCo entries' constructors, with the `mujoco` feature.
#[cfg(feature = "mujoco")]
mod mujoco_builds {
    use super::super::mujoco::{Ant, Hopper, Humanoid, Swimmer};
    use super::{EnvError, EnvOptions, MoEnv, boxed};

    pub(super) fn hopper(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Hopper::from_options("mo-hopper-v5", true, o))
    }
    pub(super) fn hopper_2obj(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Hopper::from_options("mo-hopper-2obj-v5", false, o))
    }
    pub(super) fn ant(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Ant::from_options("mo-ant-v5", true, o))
    }
    pub(super) fn ant_2obj(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Ant::from_options("mo-ant-2obj-v5", false, o))
    }
    pub(super) fn humanoid(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Humanoid::from_options("mo-humanoid-v5", o))
    }
    pub(super) fn swimmer(o: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        boxed(Swimmer::from_options("mo-swimmer-v5", o))
    }
}

/// The MuJoCo entries without the `mujoco` feature: an error saying how to get them.
#[cfg(not(feature = "mujoco"))]
mod mujoco_builds {
    use super::{EnvError, EnvOptions, MoEnv};

    fn needs_feature(id: &str) -> EnvError {
        EnvError::Other(format!(
            "{id} is a native MuJoCo env, and this d3po-train was built without the cargo \
             feature `mujoco`: install MuJoCo with `bash scripts/setup-mujoco.sh`, then build \
             with `--features mujoco` (e.g. `cargo build --release -p d3po-train --features \
             mujoco`); or use `gym:{id}`, the Python env of the MO-Gymnasium bridge"
        ))
    }
    pub(super) fn hopper(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-hopper-v5"))
    }
    pub(super) fn hopper_2obj(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-hopper-2obj-v5"))
    }
    pub(super) fn ant(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-ant-v5"))
    }
    pub(super) fn ant_2obj(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-ant-2obj-v5"))
    }
    pub(super) fn humanoid(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-humanoid-v5"))
    }
    pub(super) fn swimmer(_: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
        Err(needs_feature("mo-swimmer-v5"))
    }
}

/// All registered ids, in a stable order.
pub fn ids() -> Vec<&'static str> {
    ENTRIES.iter().map(|e| e.id).collect()
}

/// The limit an id is registered with, or `None` for an unknown id
/// (`Some(None)`: registered without a limit).
pub fn registered_limit(id: &str) -> Option<Option<usize>> {
    ENTRIES
        .iter()
        .find(|e| e.id == id)
        .map(|e| e.max_episode_steps)
}

fn unknown(id: &str, bridge: Option<String>) -> EnvError {
    EnvError::UnknownId {
        id: id.to_string(),
        known: ids().into_iter().map(String::from).collect(),
        bridge,
    }
}

/// The Python id for `id` if it goes to the bridge: `gym:X` → `X`; a plain
/// id goes to Python only when no native env has it.
pub fn python_id(id: &str) -> Option<&str> {
    match id.strip_prefix(gym::PREFIX) {
        Some(rest) => Some(rest),
        None if registered_limit(id).is_none() => Some(id),
        None => None,
    }
}

/// The known front of native env `id` (see [`MoEnv::known_front`]); `None`
/// for Python envs (not started just to ask) and envs without one.
pub fn known_front(id: &str, options: EnvOptions, gamma: f64) -> Option<Vec<Vec<f64>>> {
    if python_id(id).is_some() {
        return None;
    }
    make(id, options).ok()?.known_front(gamma)
}

/// Objective names of env `id` without simulating anything heavy: a native
/// env's spec, or the bridge's table for the Python envs the paper lists.
pub fn objective_names(id: &str, options: EnvOptions) -> Option<Vec<String>> {
    match python_id(id) {
        Some(py) => gym::protocol::known_objectives(py),
        None => make(id, options).ok().map(|e| e.spec().objectives.clone()),
    }
}

/// A bridge error for `id` as the user should see it: for a plain id (no
/// `gym:`), a bridge that cannot provide it means the id is unknown, so
/// [`EnvError::NoPythonEnv`] becomes [`EnvError::UnknownId`] carrying the
/// bridge's reason. Other errors pass through.
pub fn bridge_error(id: &str, error: EnvError) -> EnvError {
    match error {
        EnvError::NoPythonEnv { reason, .. } if !id.starts_with(gym::PREFIX) => {
            unknown(id, Some(reason))
        }
        e => e,
    }
}

/// Builds the environment `id` with its registered episode limit.
///
/// Ids no native env has (and `gym:ID`) go to the Python bridge; a plain id
/// that the bridge cannot provide either is [`EnvError::UnknownId`].
pub fn make(id: &str, options: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
    match python_id(id) {
        Some(python_id) => match GymEnv::new(python_id, options) {
            Ok(env) => Ok(Box::new(env)),
            Err(e) => Err(bridge_error(id, e)),
        },
        None => make_native(id, options),
    }
}

/// Builds the native environment `id` (no Python fall-through).
pub fn make_native(id: &str, mut options: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
    let entry = ENTRIES
        .iter()
        .find(|e| e.id == id)
        .ok_or_else(|| unknown(id, None))?;
    let limit = options.take(id, "max_episode_steps", |v| match v {
        "none" => Some(None),
        _ => v.parse::<usize>().ok().filter(|&n| n > 0).map(Some),
    })?;
    let env = (entry.build)(options)?;
    match limit.unwrap_or(entry.max_episode_steps) {
        Some(n) => Ok(Box::new(TimeLimit::new(env, n)?)),
        None => Ok(env),
    }
}

/// The spec `make(id, options)` would give (builds the env to learn it).
pub fn spec(id: &str, options: EnvOptions) -> Result<EnvSpec, EnvError> {
    make(id, options).map(|env| env.spec().clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_ids_list_the_known_ones() {
        match make_native("nope-v0", EnvOptions::new()) {
            Err(EnvError::UnknownId { id, known, bridge }) => {
                assert_eq!(bridge, None, "the native lookup does not ask Python");
                assert_eq!(id, "nope-v0");
                assert!(known.iter().any(|k| k == "deep-sea-treasure-v0"));
                assert!(known.iter().any(|k| k == "building-9d"));
            }
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("made an unknown env"),
        }
    }

    #[cfg(not(feature = "mujoco"))]
    #[test]
    fn mujoco_ids_without_the_feature_name_it_and_the_script() {
        for id in [
            "mo-hopper-v5",
            "mo-hopper-2obj-v5",
            "mo-ant-v5",
            "mo-ant-2obj-v5",
            "mo-humanoid-v5",
            "mo-swimmer-v5",
        ] {
            assert_eq!(python_id(id), None, "{id} must not fall through to Python");
            match make(id, EnvOptions::new()) {
                Err(e) => {
                    let text = e.to_string();
                    assert!(text.contains("`mujoco`"), "{text}");
                    assert!(text.contains("scripts/setup-mujoco.sh"), "{text}");
                    assert!(text.contains(&format!("gym:{id}")), "{text}");
                }
                Ok(_) => panic!("{id} built without MuJoCo"),
            }
        }
        assert_eq!(python_id("gym:mo-hopper-v5"), Some("mo-hopper-v5"));
    }

    #[test]
    fn limit_option_overrides_and_removes() {
        let s = spec("mo-mountaincar-v0", EnvOptions::new()).unwrap();
        assert_eq!(s.max_episode_steps, Some(200));
        let s = spec(
            "mo-mountaincar-v0",
            EnvOptions::new().with("max_episode_steps", 1000),
        )
        .unwrap();
        assert_eq!(s.max_episode_steps, Some(1000));
        let s = spec(
            "mo-mountaincar-v0",
            EnvOptions::new().with("max_episode_steps", "none"),
        )
        .unwrap();
        assert_eq!(s.max_episode_steps, None);
        assert!(matches!(
            make(
                "mo-mountaincar-v0",
                EnvOptions::new().with("max_episode_steps", 0)
            ),
            Err(EnvError::BadOption { .. })
        ));
        assert!(matches!(
            make("mo-mountaincar-v0", EnvOptions::new().with("colour", "red")),
            Err(EnvError::BadOption { .. })
        ));
    }
}

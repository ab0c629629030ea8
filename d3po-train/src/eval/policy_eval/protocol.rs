//! Evaluation protocols. Where a source leaves a detail open, the choice is
//! ours and documented here and in docs/METRICS.md.
//!
//! | | `paper` (App. I) | `authors` (their `eval_morl.py`, docs/ANCHORS.md §1) |
//! |---|---|---|
//! | preferences | 100 Riesz-energy weights, seed 42 (count: our choice) | 1024 Dirichlet(1), seeded |
//! | episodes / preference | 5 (morl-baselines' `policy_evaluation_mo` default; paper silent) | 1 |
//! | returns | discounted, γ from [`EnvSpec::gamma`] (0.99 MuJoCo etc., 1 Building) | undiscounted (γ = 1) |
//! | front | Pareto filter of the per-preference mean returns | Pareto filter, crowding-distance cut to ≤ 1024 |
//! | EU weights (morl-baselines EU) | 100 energy weights, seed 42 | the same (the facts do not say; our choice) |
//!
//! Both use deterministic actions and the env's reference point.
//!
//! [`EnvSpec::gamma`]: crate::env::EnvSpec::gamma

use serde::{Deserialize, Serialize};

use crate::eval::HvOptions;
use crate::eval::summary::DEFAULT_EU_WEIGHTS;
use crate::eval::weights::PreferenceSet;

/// Which protocol a report follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProtocolName {
    /// The paper's App. I.
    Paper,
    /// The authors' public code.
    Authors,
}

/// Settings of one evaluation (serialised into the report).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    /// Which protocol these settings implement (or started from).
    pub name: ProtocolName,
    /// Discount for the returns; `None` = the environment's `EnvSpec::gamma`.
    pub gamma: Option<f64>,
    /// Reference point; `None` = the environment's `EnvSpec::ref_point`.
    pub ref_point: Option<Vec<f64>>,
    /// Crowding-distance cut of the front to at most this many points.
    pub max_front_points: Option<usize>,
    /// Weights of the morl-baselines EU.
    pub eu_weights: PreferenceSet,
    /// Base of the episode seeds (see [`super::episode_seed`]).
    pub seed: u64,
    /// Step cap per episode; `None` = the env's `max_episode_steps`, or
    /// 100 000 if it has none. An episode cut by this cap is counted in the
    /// report.
    pub max_episode_steps: Option<usize>,
    /// Hypervolume options (not serialised; the report's HV says its method).
    #[serde(skip)]
    pub hv: HvOptions,
}

impl Protocol {
    /// The paper's App. I protocol (see the module table).
    pub fn paper(seed: u64) -> Self {
        Protocol {
            name: ProtocolName::Paper,
            gamma: None,
            ref_point: None,
            max_front_points: None,
            eu_weights: DEFAULT_EU_WEIGHTS,
            seed,
            max_episode_steps: None,
            hv: HvOptions::default(),
        }
    }

    /// The authors' code's protocol (see the module table).
    pub fn authors(seed: u64) -> Self {
        Protocol {
            name: ProtocolName::Authors,
            gamma: Some(1.0),
            max_front_points: Some(1024),
            ..Protocol::paper(seed)
        }
    }

    /// The protocol's preference set.
    pub fn default_preferences(&self) -> PreferenceSet {
        match self.name {
            ProtocolName::Paper => PreferenceSet::Energy {
                count: 100,
                seed: 42,
            },
            ProtocolName::Authors => PreferenceSet::Dirichlet {
                count: 1024,
                seed: self.seed,
            },
        }
    }

    /// The protocol's episodes per preference.
    pub fn default_episodes(&self) -> usize {
        match self.name {
            ProtocolName::Paper => 5,
            ProtocolName::Authors => 1,
        }
    }
}

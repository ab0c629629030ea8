//! `GET /api/meta`: what the page needs to lay itself out — objectives,
//! dimensions, service names and how to draw the rollout.

use serde_json::{Value, json};

use crate::demo::ipc::ServiceNames;
use crate::env::building::{self, Building9d};
use crate::env::{ActionSpace, EnvOptions, EnvSpec};

/// Observation entries of building-9d after the 23 zone temperatures.
const BUILDING_EXTRA_OBS: [&str; 6] = [
    "outdoor °C",
    "solar (GHI, norm.)",
    "ground °C",
    "occupant power / kW",
    "carbon intensity",
    "electricity price",
];

/// The page's metadata for `spec`.
pub fn meta(
    spec: &EnvSpec,
    options: &EnvOptions,
    services: &ServiceNames,
    model: &str,
) -> anyhow::Result<Value> {
    let (action_kind, action_low, action_high) = match &spec.action_space {
        ActionSpace::Box(b) => ("box", finite(&b.low), finite(&b.high)),
        ActionSpace::Discrete { n } => ("discrete", vec![Some(0.0)], vec![Some(*n as f64 - 1.0)]),
    };
    let render = if spec.id == building::ENV_ID {
        building_view(options)?
    } else {
        json!({
            "kind": "state",
            "note": format!(
                "Rendered frames are not available for {}: this build has no off-screen \
                 renderer, so the page plots the observation vector instead.",
                spec.id
            ),
            "obs_low": finite(&spec.obs_space.low),
            "obs_high": finite(&spec.obs_space.high),
        })
    };
    Ok(json!({
        "env_id": spec.id,
        "model": model,
        "objectives": spec.objectives,
        "obs_dim": spec.obs_dim(),
        "action_dim": spec.action_space.len(),
        "action_kind": action_kind,
        "action_low": action_low,
        "action_high": action_high,
        "max_episode_steps": spec.max_episode_steps,
        "services": {
            "pref": services.pref,
            "telemetry": services.telemetry,
            "control": services.control,
        },
        "render": render,
    }))
}

/// ±∞ bounds become `null` (JSON has no infinity).
fn finite(v: &[f64]) -> Vec<Option<f64>> {
    v.iter().map(|x| x.is_finite().then_some(*x)).collect()
}

/// Floor plan of building-9d: zone boxes, reward floors, the °C scaling.
fn building_view(options: &EnvOptions) -> anyhow::Result<Value> {
    let env = Building9d::new(options.clone())?;
    let (low, high) = Building9d::unscaled_obs_bounds();
    let floors: Vec<[usize; 2]> = building::REWARD_FLOORS
        .iter()
        .map(|r| [r.start, r.end])
        .collect();
    Ok(json!({
        "kind": "building",
        "target_c": building::TARGET_TEMP,
        "zones": env.zone_plans(),
        "floors": floors,
        "obs_low": low,
        "obs_high": high,
        "extra_obs": BUILDING_EXTRA_OBS,
        "hvac_kw": 8.0,
    }))
}

//! Loading the model and checking it against the environment, shared by the
//! server (which refuses to start on a mismatch) and the policy process.

use std::path::Path;

use anyhow::{Context, anyhow, bail, ensure};

use crate::env::{ActionSpace, EnvOptions, EnvSpec, make};

/// A model file read and checked against its environment.
pub struct CheckedModel {
    /// The file's bytes (the policy borrows its parameters from a copy).
    pub bytes: Vec<u8>,
    /// Environment id in use (`--env`, or the one stored in the model).
    pub env_id: String,
    /// That environment's spec.
    pub spec: EnvSpec,
}

impl CheckedModel {
    /// Reads `path` and checks its dimensions and action space against the
    /// env `env` (default: the id in the model header).
    pub fn load(path: &Path, env: Option<&str>, options: &EnvOptions) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("reading the model {}", path.display()))?;
        let mut storage = vec![0f32; bytes.len() / 4 + 1];
        let policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage)
            .map_err(|e| anyhow!("{}: not a usable d3po model: {e}", path.display()))?;
        let stored = d3po_infer::ModelFile::parse(&bytes)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?
            .header
            .env_id
            .to_string();
        let env_id = env.map(str::to_owned).unwrap_or(stored.clone());
        ensure!(
            !env_id.is_empty(),
            "{}: the model names no environment; pass --env",
            path.display()
        );
        let spec = make(&env_id, options.clone())?.spec().clone();
        ensure!(
            spec.obs_dim() == policy.obs_dim() && spec.reward_dim() == policy.pref_dim(),
            "{}: the model expects {} observations and {} objectives, {env_id} has {} and {} \
             (model trained on `{stored}`)",
            path.display(),
            policy.obs_dim(),
            policy.pref_dim(),
            spec.obs_dim(),
            spec.reward_dim()
        );
        match (&spec.action_space, policy.layout().action()) {
            (ActionSpace::Box(b), d3po_infer::ActionSpace::Continuous { dim, .. })
                if b.dim() == dim as usize => {}
            (ActionSpace::Discrete { n }, d3po_infer::ActionSpace::Discrete { n: k })
                if *n == k as usize => {}
            _ => bail!(
                "{}: the model's action space does not match {env_id}'s",
                path.display()
            ),
        }
        ensure!(
            spec.obs_dim() <= super::wire::MAX_DEMO_OBS,
            "{env_id} has {} observation values; the demo's telemetry carries at most {}",
            spec.obs_dim(),
            super::wire::MAX_DEMO_OBS
        );
        Ok(CheckedModel {
            bytes,
            env_id,
            spec,
        })
    }
}

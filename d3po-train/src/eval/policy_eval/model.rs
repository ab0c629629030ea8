//! A model file read and checked against the environment it will run on,
//! shared by `eval` and the demo (which refuse a mismatch before any episode).

use std::path::Path;

use anyhow::{Context, anyhow, bail, ensure};

use crate::env::{ActionSpace, EnvOptions, EnvSpec, make};

/// A model file whose dimensions and action space fit its environment.
pub struct CheckedModel {
    /// The file's bytes (a policy borrows its parameters from a copy).
    pub bytes: Vec<u8>,
    /// Environment id in use (the one asked for, or the one stored in the model).
    pub env_id: String,
    /// The id stored in the model header (may be empty or differ from `env_id`).
    pub trained_on: String,
    /// That environment's spec.
    pub spec: EnvSpec,
}

impl CheckedModel {
    /// Reads `path` and checks it against env `env` (default: the id in the
    /// model header) built with `options`.
    pub fn load(path: &Path, env: Option<&str>, options: &EnvOptions) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("reading the model {}", path.display()))?;
        let mut storage = vec![0f32; bytes.len() / 4 + 1];
        let policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage)
            .map_err(|e| anyhow!("{}: not a usable d3po model: {e}", path.display()))?;
        let trained_on = d3po_infer::ModelFile::parse(&bytes)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?
            .header
            .env_id
            .to_string();
        let env_id = env.map(str::to_owned).unwrap_or(trained_on.clone());
        ensure!(
            !env_id.is_empty(),
            "{}: the model names no environment; pass --env",
            path.display()
        );
        let spec = make(&env_id, options.clone())?.spec().clone();
        ensure!(
            spec.obs_dim() == policy.obs_dim() && spec.reward_dim() == policy.pref_dim(),
            "{}: the model expects {} observations and {} objectives, {env_id} has {} and {} \
             (model trained on `{trained_on}`)",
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
        Ok(CheckedModel {
            bytes,
            env_id,
            trained_on,
            spec,
        })
    }
}

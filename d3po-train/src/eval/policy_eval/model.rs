//! A model file read and checked against the environment it will run on,
//! shared by `eval` and the demo (which refuse a mismatch before any episode).

use std::io::Read as _;
use std::path::Path;

use anyhow::{Context, anyhow, bail, ensure};
use d3po_infer::limits::MAX_FILE_LEN;

use crate::env::{ActionSpace, EnvOptions, EnvSpec, make, registry::python_id};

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
    ///
    /// A model file is data: an id from its header never starts the Python
    /// bridge, which would import the module an id `gym:module:Env-v0`
    /// names — code the file's author chose. Such a model needs an explicit
    /// `env` (`--env`); native ids from the header are fine.
    pub fn load(path: &Path, env: Option<&str>, options: &EnvOptions) -> anyhow::Result<Self> {
        let bytes = read_model_file(path)?;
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
        if env.is_none()
            && let Some(py) = python_id(&env_id)
        {
            bail!(
                "{}: the model names `{env_id}`, an environment of the Python bridge; a model \
                 file does not start Python on its own (it would run the code that id \
                 imports): pass --env gym:{py} if you trust it",
                path.display()
            );
        }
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

/// Reads a model file, refusing one larger than the format allows
/// ([`MAX_FILE_LEN`]) before reading it: by its size when it has one, and by
/// reading at most one byte more than the limit when it has none (`/dev/zero`,
/// a pipe), so no input costs more memory than the largest model.
fn read_model_file(path: &Path) -> anyhow::Result<Vec<u8>> {
    let limit = MAX_FILE_LEN as u64;
    let file = std::fs::File::open(path)
        .with_context(|| format!("reading the model {}", path.display()))?;
    let size = file
        .metadata()
        .with_context(|| format!("reading the model {}", path.display()))?
        .len();
    ensure!(
        size <= limit,
        "{}: {size} bytes is larger than a d3po model file can be ({limit} bytes at most, \
         docs/MODEL_FORMAT.md)",
        path.display()
    );
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("reading the model {}", path.display()))?;
    ensure!(
        bytes.len() as u64 <= limit,
        "{}: more than {limit} bytes, larger than a d3po model file can be ({limit} bytes at \
         most, docs/MODEL_FORMAT.md); stopped reading there",
        path.display()
    );
    Ok(bytes)
}

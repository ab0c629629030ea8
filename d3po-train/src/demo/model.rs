//! Loading the model and checking it against the environment, shared by the
//! server (which refuses to start on a mismatch) and the policy process.

use std::path::Path;

use anyhow::ensure;

use crate::env::EnvOptions;
pub use crate::eval::policy_eval::CheckedModel;

/// [`CheckedModel::load`], plus the demo's own limit: the observation must
/// fit a telemetry sample.
pub fn load(path: &Path, env: Option<&str>, options: &EnvOptions) -> anyhow::Result<CheckedModel> {
    let checked = CheckedModel::load(path, env, options)?;
    ensure!(
        checked.spec.obs_dim() <= super::wire::MAX_DEMO_OBS,
        "{} has {} observation values; the demo's telemetry carries at most {}",
        checked.env_id,
        checked.spec.obs_dim(),
        super::wire::MAX_DEMO_OBS
    );
    Ok(checked)
}

//! Export of a trained actor to the d3po-infer model file (docs/MODEL_FORMAT.md).
//!
//! The trainer's parameter layout (per layer W input-major, then b) is the
//! file's, so the network is copied as is; the observation normaliser is
//! frozen into the header's mean/var, and continuous actions are squashed to
//! the env's bounds the way training did (clip, or tanh; see `ActionSquash`).

use crate::algo::ActionSquash;
use crate::algo::agent::{Actor, Head};
use crate::algo::normalize::RunningMeanStd;
use crate::env::{ActionSpace, EnvSpec};
use anyhow::{Context, bail, ensure};
use d3po_infer::format::{Activation, Header, Layout, Squash, encoded_len, write_model};
use d3po_infer::limits::MAX_HIDDEN_LAYERS;

/// Same ε as the trainer's normaliser (`RunningMeanStd::normalize`).
pub const OBS_EPSILON: f32 = 1e-8;

/// Encodes `actor` for `spec`. `obs` is the frozen normaliser (None: the
/// identity, no clip); `obs_clip` its clip; `squash` how the mean becomes an
/// action (as in training).
pub fn encode(
    actor: &Actor,
    obs: Option<&RunningMeanStd>,
    obs_clip: f64,
    squash: ActionSquash,
    spec: &EnvSpec,
) -> anyhow::Result<Vec<u8>> {
    let obs_dim = spec.obs_dim();
    let pref_dim = spec.reward_dim();
    ensure!(
        actor.mlp.input_dim() == obs_dim + pref_dim,
        "actor input {} ≠ obs {obs_dim} + objectives {pref_dim}",
        actor.mlp.input_dim()
    );
    let hidden: Vec<usize> = actor.mlp.sizes()[1..actor.mlp.sizes().len() - 1].to_vec();
    ensure!(
        hidden.len() <= MAX_HIDDEN_LAYERS,
        "{} hidden layers; the model format holds {MAX_HIDDEN_LAYERS}",
        hidden.len()
    );
    let mut hidden_sizes = [0u32; MAX_HIDDEN_LAYERS];
    for (h, &w) in hidden_sizes.iter_mut().zip(&hidden) {
        *h = u32::try_from(w).context("hidden width")?;
    }
    let action = match (&actor.head, &spec.action_space) {
        (Head::Gaussian { dim }, ActionSpace::Box(_)) => d3po_infer::ActionSpace::Continuous {
            dim: *dim as u32,
            squash: match squash {
                // The mean is treated as the env treats a sample.
                ActionSquash::Clip if spec.clips_actions => Squash::Clip,
                ActionSquash::Clip => Squash::Identity,
                ActionSquash::Tanh => Squash::Tanh,
            },
        },
        (Head::Categorical { n }, ActionSpace::Discrete { .. }) => {
            d3po_infer::ActionSpace::Discrete { n: *n as u32 }
        }
        _ => bail!(
            "actor head {:?} does not fit the action space of {}",
            actor.head,
            spec.id
        ),
    };
    let objectives = spec.objectives.join("\n");
    let header = Header {
        obs_dim: obs_dim as u32,
        pref_dim: pref_dim as u32,
        action,
        hidden_layers: hidden.len() as u8,
        hidden_sizes,
        activation: Activation::Tanh,
        // Without normalisation: mean 0, var 1 and a clip no finite f32 reaches.
        obs_clip: if obs.is_some() {
            obs_clip as f32
        } else {
            f32::MAX
        },
        obs_epsilon: OBS_EPSILON,
        objectives: &objectives,
        env_id: &spec.id,
    };
    let layout = Layout::from_header(&header).map_err(|e| anyhow::anyhow!("model header: {e}"))?;
    let mut params = vec![0f32; layout.param_count()];
    match obs {
        Some(rms) => {
            params[layout.obs_mean()]
                .iter_mut()
                .zip(&rms.mean)
                .for_each(|(p, &m)| *p = m as f32);
            params[layout.obs_var()]
                .iter_mut()
                .zip(&rms.var)
                .for_each(|(p, &v)| *p = v as f32);
        }
        None => params[layout.obs_var()].fill(1.0),
    }
    if let ActionSpace::Box(b) = &spec.action_space {
        ensure!(
            b.low
                .iter()
                .chain(&b.high)
                .all(|v| v.is_finite() && v.abs() <= f32::MAX as f64),
            "{}: the model file needs finite action bounds to clip to",
            spec.id
        );
        params[layout.action_low()]
            .iter_mut()
            .zip(&b.low)
            .for_each(|(p, &l)| *p = l as f32);
        params[layout.action_high()]
            .iter_mut()
            .zip(&b.high)
            .for_each(|(p, &h)| *p = h as f32);
        params[layout.log_std()].copy_from_slice(&actor.log_std);
    }
    for l in 0..actor.mlp.layers() {
        let (w_at, b_at) = actor.mlp.layer_offsets(l);
        let n = actor.mlp.sizes()[l + 1];
        params[layout.weights(l)].copy_from_slice(&actor.mlp.params()[w_at..b_at]);
        params[layout.bias(l)].copy_from_slice(&actor.mlp.params()[b_at..b_at + n]);
    }
    let mut bytes =
        vec![0u8; encoded_len(&header).map_err(|e| anyhow::anyhow!("model size: {e}"))?];
    write_model(&header, &params, &mut bytes)
        .map_err(|e| anyhow::anyhow!("model encoding: {e}"))?;
    Ok(bytes)
}

//! The three places ω can meet PPO's clipped surrogate (paper App. F,
//! Eq. 11–13). Each works on a minibatch of `B` samples with `d`
//! objectives (`adv` and `omega` are `[B × d]`) and returns the surrogate
//! objective J (to maximise) and ∂J/∂ρ_t per sample, so the caller can
//! chain through ρ = exp(log π − log π_old) for any action distribution.

/// J and its gradient with respect to each ratio.
pub struct Surrogate {
    pub objective: f64,
    pub d_ratio: Vec<f64>,
    /// Fraction of (sample, surrogate) terms whose clipped branch was active.
    pub clip_fraction: f64,
}

/// min(ρA, clip(ρ, 1−ε, 1+ε)A) and its derivative in ρ (0 on the clipped branch).
fn clipped(ratio: f64, adv: f64, eps: f64) -> (f64, f64, bool) {
    let unclipped = ratio * adv;
    let clipped = ratio.clamp(1.0 - eps, 1.0 + eps) * adv;
    if unclipped <= clipped {
        (unclipped, adv, false)
    } else {
        (clipped, 0.0, true)
    }
}

/// How LSW scales the advantage columns before the per-objective surrogates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdvScale {
    /// As they are (App. F's Eq. 13 on raw advantages).
    Raw,
    /// Each objective z-scored on its own (every objective at unit scale).
    PerObjective,
    /// Each centred on its own mean, all divided by one shared std (the
    /// root of the mean of the column variances): units kept across objectives.
    Shared,
}

/// Batch mean and unbiased variance (as torch's `.std()` in PPO implementations).
fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var)
}

/// z-score over the batch (the usual PPO advantage normalisation).
fn zscore(v: &mut [f64]) {
    let (mean, var) = mean_var(v);
    let std = var.sqrt() + 1e-8;
    v.iter_mut().for_each(|x| *x = (*x - mean) / std);
}

/// Column `i` of a `[B × d]` matrix, as f64.
fn column(m: &[f32], d: usize, i: usize) -> Vec<f64> {
    m.iter().skip(i).step_by(d).map(|&x| x as f64).collect()
}

/// One clipped surrogate on a scalar advantage per sample.
fn single(ratio: &[f64], scalar_adv: &[f64], eps: f64) -> Surrogate {
    let b = ratio.len() as f64;
    let (mut j, mut clipped_n) = (0.0, 0usize);
    let d_ratio = ratio
        .iter()
        .zip(scalar_adv)
        .map(|(&r, &a)| {
            let (v, g, c) = clipped(r, a, eps);
            j += v / b;
            clipped_n += c as usize;
            g / b
        })
        .collect();
    Surrogate {
        objective: j,
        d_ratio,
        clip_fraction: clipped_n as f64 / b,
    }
}

/// **ES** (Eq. 11): the advantage is scalarised first, `ω·A`, and that scalar
/// (normalised if `norm_adv`, as single-objective PPO does) enters one
/// clipped surrogate.
pub fn early_scalarization(
    ratio: &[f64],
    adv: &[f32],
    omega: &[f32],
    d: usize,
    eps: f64,
    norm_adv: bool,
) -> Surrogate {
    let mut s: Vec<f64> = adv
        .chunks_exact(d)
        .zip(omega.chunks_exact(d))
        .map(|(a, w)| a.iter().zip(w).map(|(&a, &w)| a as f64 * w as f64).sum())
        .collect();
    if norm_adv {
        zscore(&mut s);
    }
    single(ratio, &s, eps)
}

/// **MVS** (Eq. 12): each objective's advantage is normalised on its own,
/// then weighted by ω and summed; the sum enters one clipped surrogate.
pub fn mid_vectorial_scalarization(
    ratio: &[f64],
    adv: &[f32],
    omega: &[f32],
    d: usize,
    eps: f64,
) -> Surrogate {
    let mut s = vec![0.0; ratio.len()];
    for i in 0..d {
        let mut a = column(adv, d, i);
        zscore(&mut a);
        for (t, st) in s.iter_mut().enumerate() {
            *st += omega[t * d + i] as f64 * a[t];
        }
    }
    single(ratio, &s, eps)
}

/// **LSW** (Eq. 1, 3, 13 — D3PO's default): one clipped surrogate per
/// objective on its own advantage column (scaled as `scale` says), and ω
/// weights the *clipped* terms.
pub fn late_stage_weighting(
    ratio: &[f64],
    adv: &[f32],
    omega: &[f32],
    d: usize,
    eps: f64,
    scale: AdvScale,
) -> Surrogate {
    let b = ratio.len() as f64;
    let mut out = Surrogate {
        objective: 0.0,
        d_ratio: vec![0.0; ratio.len()],
        clip_fraction: 0.0,
    };
    let mut columns: Vec<Vec<f64>> = (0..d).map(|i| column(adv, d, i)).collect();
    match scale {
        AdvScale::Raw => {}
        AdvScale::PerObjective => columns.iter_mut().for_each(|a| zscore(a)),
        AdvScale::Shared => {
            let stats: Vec<(f64, f64)> = columns.iter().map(|a| mean_var(a)).collect();
            let std = (stats.iter().map(|s| s.1).sum::<f64>() / d.max(1) as f64).sqrt() + 1e-8;
            for (a, (mean, _)) in columns.iter_mut().zip(stats) {
                a.iter_mut().for_each(|x| *x = (*x - mean) / std);
            }
        }
    }
    for (i, a) in columns.iter().enumerate() {
        for (t, &r) in ratio.iter().enumerate() {
            let w = omega[t * d + i] as f64;
            let (v, g, c) = clipped(r, a[t], eps);
            out.objective += w * v / b;
            out.d_ratio[t] += w * g / b;
            out.clip_fraction += c as u8 as f64 / (b * d as f64);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clipped_branch_has_no_gradient() {
        assert_eq!(clipped(1.5, 2.0, 0.2), (2.4, 0.0, true)); // A > 0, ρ above 1 + ε
        assert_eq!(clipped(1.5, -2.0, 0.2), (-3.0, -2.0, false)); // A < 0: the min keeps ρA
        assert_eq!(clipped(0.5, -2.0, 0.2), (-1.6, 0.0, true));
        assert_eq!(clipped(1.1, 1.0, 0.2), (1.1, 1.0, false));
    }

    /// Two objectives in conflict: A = (+1, −1), ω = (½, ½), ρ = 1.3 > 1 + ε.
    /// ES sees ω·A = 0: no signal. LSW clips the positive objective (no
    /// gradient) and keeps the negative one's: the sample is pushed down.
    #[test]
    fn lsw_keeps_a_signal_that_es_cancels() {
        let (ratio, adv, omega) = ([1.3], [1.0f32, -1.0], [0.5f32, 0.5]);
        let es = early_scalarization(&ratio, &adv, &omega, 2, 0.2, false);
        assert_eq!((es.objective, es.d_ratio[0]), (0.0, 0.0));
        let lsw = late_stage_weighting(&ratio, &adv, &omega, 2, 0.2, AdvScale::Raw);
        assert!((lsw.objective - (0.5 * 1.2 - 0.5 * 1.3)).abs() < 1e-12);
        assert_eq!(lsw.d_ratio[0], -0.5);
        assert_eq!(lsw.clip_fraction, 0.5);
    }

    /// The paper's Example F.1: ω = (½, ½), A = (+1, −0.9), ρ above 1 + ε.
    /// ES sees ω·A = 0.05 > 0 with ρ clipped: zero gradient. LSW clips
    /// objective 1 and keeps objective 2: ∂J/∂ρ = ½ · (−0.9) = −0.45.
    #[test]
    fn example_f1() {
        let (ratio, adv, omega) = ([1.25], [1.0f32, -0.9], [0.5f32, 0.5]);
        let es = early_scalarization(&ratio, &adv, &omega, 2, 0.2, false);
        assert_eq!(es.d_ratio[0], 0.0);
        let lsw = late_stage_weighting(&ratio, &adv, &omega, 2, 0.2, AdvScale::Raw);
        assert!((lsw.d_ratio[0] + 0.45).abs() < 1e-7, "{}", lsw.d_ratio[0]);
    }

    /// Lemma F.1: inside the trust region (no clipping) the three agree when
    /// advantages are not renormalised, since ω·A is linear; with aligned
    /// signs and ρ outside the region, ES and LSW clip the same samples.
    #[test]
    fn lemma_f1_cases() {
        let ratio = [0.9, 1.1, 1.05];
        let adv = [0.5f32, -0.2, 1.0, 0.3, -0.4, -0.8];
        let omega = [0.3f32, 0.7, 0.5, 0.5, 0.9, 0.1];
        let es = early_scalarization(&ratio, &adv, &omega, 2, 0.2, false);
        let lsw = late_stage_weighting(&ratio, &adv, &omega, 2, 0.2, AdvScale::Raw);
        assert!((es.objective - lsw.objective).abs() < 1e-7);
        assert!(
            es.d_ratio
                .iter()
                .zip(&lsw.d_ratio)
                .all(|(a, b)| (a - b).abs() < 1e-7)
        );
        // Aligned signs, ρ = 1.5: both objectives clipped, like their sum.
        let (r, a, w) = ([1.5], [1.0f32, 2.0], [0.4f32, 0.6]);
        let es = early_scalarization(&r, &a, &w, 2, 0.2, false);
        let lsw = late_stage_weighting(&r, &a, &w, 2, 0.2, AdvScale::Raw);
        assert_eq!((es.d_ratio[0], lsw.d_ratio[0]), (0.0, 0.0));
        assert!((es.objective - lsw.objective).abs() < 1e-7);
    }

    #[test]
    fn mvs_normalises_each_objective_before_weighting() {
        // Objective 1 has 100× the scale of objective 0; after per-objective
        // normalisation both count equally, so with ω = (½, ½) and opposite
        // signs the scalar advantage is 0 for every sample.
        let ratio = [1.0, 1.0];
        let adv = [1.0f32, -100.0, -1.0, 100.0];
        let omega = [0.5f32; 4];
        let mvs = mid_vectorial_scalarization(&ratio, &adv, &omega, 2, 0.2);
        // (Up to the 1e-8 in each std, which differs in relative size.)
        assert!(mvs.d_ratio.iter().all(|g| g.abs() < 1e-7));
        // ES without normalisation is dominated by the large objective.
        let es = early_scalarization(&ratio, &adv, &omega, 2, 0.2, false);
        assert!((es.d_ratio[0] - (-49.5 / 2.0)).abs() < 1e-9);
    }

    /// Objective 1 has 100× the spread of objective 0. Per objective, both
    /// columns become (1/√2)(1, −1); shared, they keep their 1 : 100 ratio and
    /// share the scale √((2 + 20000)/2) (unbiased column variances 2 and 20000).
    #[test]
    fn shared_scale_keeps_the_objectives_units() {
        let ratio = [1.0, 1.0];
        let adv = [1.0f32, 100.0, -1.0, -100.0];
        let omega = [0.5f32; 4];
        let std = (10001.0f64).sqrt() + 1e-8;
        let shared = late_stage_weighting(&ratio, &adv, &omega, 2, 0.2, AdvScale::Shared);
        let expect = 0.5 * (1.0 + 100.0) / std / 2.0;
        assert!(
            (shared.d_ratio[0] - expect).abs() < 1e-12,
            "{:?}",
            shared.d_ratio
        );
        assert!((shared.d_ratio[1] + expect).abs() < 1e-12);
        let per = late_stage_weighting(&ratio, &adv, &omega, 2, 0.2, AdvScale::PerObjective);
        // (The 1e-8 in each std differs in relative size between the columns.)
        let unit = 1.0 / 2.0f64.sqrt();
        assert!(
            (per.d_ratio[0] - 0.5 * unit).abs() < 1e-8,
            "{:?}",
            per.d_ratio
        );
    }

    #[test]
    fn with_one_objective_all_three_agree() {
        let ratio = [0.7, 1.0, 1.25, 0.95];
        let adv = [1.0f32, -0.5, 2.0, -1.5];
        let omega = [1.0f32; 4];
        let es = early_scalarization(&ratio, &adv, &omega, 1, 0.2, true);
        let mvs = mid_vectorial_scalarization(&ratio, &adv, &omega, 1, 0.2);
        let lsw = late_stage_weighting(&ratio, &adv, &omega, 1, 0.2, AdvScale::PerObjective);
        for (a, b) in [(&es, &mvs), (&es, &lsw)] {
            assert!((a.objective - b.objective).abs() < 1e-12);
            assert_eq!(a.d_ratio.len(), b.d_ratio.len());
            assert!(
                a.d_ratio
                    .iter()
                    .zip(&b.d_ratio)
                    .all(|(x, y)| (x - y).abs() < 1e-12)
            );
        }
    }
}

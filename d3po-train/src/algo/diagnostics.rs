//! The paper's App. E diagnostics: how much of the advantage signal early
//! scalarisation cancels, and how often per-objective gradients conflict.

use super::rows::Rows;
use crate::nn::dot;

/// Advantage cancellation rate, batch mean of `1 − |ω·A| / Σ ω_i |A_i|`
/// (samples whose denominator is 0 are skipped). 0: the objectives agree;
/// 1: ω·A cancels completely.
pub fn cancellation_rate(adv: &Rows, omega: &Rows) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (a, w) in adv.iter().zip(omega.iter()) {
        let dot: f64 = a.iter().zip(w).map(|(&a, &w)| a as f64 * w as f64).sum();
        let abs: f64 = a
            .iter()
            .zip(w)
            .map(|(&a, &w)| (a as f64).abs() * w as f64)
            .sum();
        if abs > 0.0 {
            sum += 1.0 - dot.abs() / abs;
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// Fraction of objective pairs (i < j) whose gradients have negative cosine
/// similarity. Pairs with a zero gradient are not counted.
pub fn conflict_prevalence(grads: &[Vec<f32>]) -> f64 {
    let norms: Vec<f64> = grads.iter().map(|g| dot(g, g)).collect();
    let (mut conflicts, mut pairs) = (0usize, 0usize);
    for i in 0..grads.len() {
        for j in i + 1..grads.len() {
            if norms[i] > 0.0 && norms[j] > 0.0 {
                pairs += 1;
                conflicts += (dot(&grads[i], &grads[j]) < 0.0) as usize;
            }
        }
    }
    if pairs == 0 {
        0.0
    } else {
        conflicts as f64 / pairs as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancellation_by_hand() {
        let rate = |adv: &[f32]| {
            let omega = Rows::from_flat(vec![0.5; adv.len()], 2);
            cancellation_rate(&Rows::from_flat(adv.to_vec(), 2), &omega)
        };
        // (+1, −1) with ω = (½, ½): full cancellation; (2, 2): none.
        assert_eq!(rate(&[1.0, -1.0, 2.0, 2.0]), 0.5);
        // (3, −1) with ω = (½, ½): 1 − 1/2 = 0.5.
        assert_eq!(rate(&[3.0, -1.0]), 0.5);
        assert_eq!(rate(&[0.0, 0.0]), 0.0);
    }

    #[test]
    fn conflicts_by_hand() {
        let g = vec![vec![1.0f32, 0.0], vec![-1.0, 0.1], vec![0.5, 0.5]];
        // Pairs: (0,1) negative, (0,2) positive, (1,2) negative → 2/3.
        assert!((conflict_prevalence(&g) - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(conflict_prevalence(&[vec![1.0], vec![0.0]]), 0.0);
    }
}

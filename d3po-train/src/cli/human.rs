//! Numbers in the lines people read (progress, summaries on stderr): fixed
//! point while that is short, scientific beyond, so a 9-objective
//! hypervolume reads `3.799e31` rather than 32 digits. Machine outputs (JSON,
//! CSV, metrics.jsonl) keep full numbers and do not use this.

use std::fmt;

/// `x` for a human: `{:.N}` (default 6 decimals) for 10⁻³ ≤ |x| < 10⁶ and
/// for 0, else 4 significant digits in scientific notation (`-1.235e7`).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-3..1e6).contains(&x.abs()) {
            write!(f, "{x:.*}", f.precision().unwrap_or(6))
        } else {
            write!(f, "{x:.3e}")
        }
    }
}

/// A vector as `[a, b, …]`, each entry as [`Num`] with `decimals`.
pub fn list(values: &[f64], decimals: usize) -> String {
    let items: Vec<String> = values
        .iter()
        .map(|&v| format!("{:.*}", decimals, Num(v)))
        .collect();
    format!("[{}]", items.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_stay_fixed_long_ones_go_scientific() {
        // The main job's final HV, as it was printed before.
        let hv = 37988989303039066566071995596800.0;
        assert_eq!(Num(hv).to_string(), "3.799e31");
        assert_eq!(format!("{:.4}", Num(0.8412345)), "0.8412");
        assert_eq!(Num(123456.5).to_string(), "123456.500000");
        assert_eq!(Num(-2_500_000.0).to_string(), "-2.500e6");
        assert_eq!(Num(0.0).to_string(), "0.000000");
        assert_eq!(Num(2.5e-5).to_string(), "2.500e-5");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(list(&[1.5, -3.2e9], 3), "[1.500, -3.200e9]");
    }
}

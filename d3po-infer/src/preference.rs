use crate::error::Error;
use crate::limits::MAX_PREF_DIM;

/// A checked preference vector ω on the probability simplex.
///
/// [`Preference::new`] rejects an empty or too-long vector, NaN/±∞, negative
/// entries and an all-zero vector. A vector that is valid but does not sum to
/// one is **normalised** by its sum (ω / Σω), so `[2, 2]` means `[0.5, 0.5]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preference {
    values: [f32; MAX_PREF_DIM],
    dim: usize,
}

impl Preference {
    /// Validates and normalises `raw`.
    pub fn new(raw: &[f32]) -> Result<Self, Error> {
        if raw.is_empty() || raw.len() > MAX_PREF_DIM {
            return Err(Error::PrefDimOutOfRange {
                found: raw.len(),
                max: MAX_PREF_DIM,
            });
        }
        let mut sum = 0.0f32;
        for (index, &w) in raw.iter().enumerate() {
            if !w.is_finite() {
                return Err(Error::PrefNonFinite { index });
            }
            if w < 0.0 {
                return Err(Error::PrefNegative { index });
            }
            sum += w;
        }
        if sum <= 0.0 {
            return Err(Error::PrefZero);
        }
        // f32 only: on a single-precision FPU f64 would link soft-double
        // routines and run them on every `act`. Huge finite entries can
        // overflow the sum to ∞; then normalise them scaled by 2⁻²⁴ (exact
        // for every entry whose share is representable), whose sum cannot.
        let scale = if sum.is_finite() {
            1.0
        } else {
            1.0 / 16_777_216.0
        };
        if scale != 1.0 {
            sum = raw.iter().map(|&w| w * scale).sum();
        }
        let mut values = [0.0f32; MAX_PREF_DIM];
        for (v, &w) in values.iter_mut().zip(raw) {
            *v = w * scale / sum;
        }
        Ok(Preference {
            values,
            dim: raw.len(),
        })
    }

    /// Validates `raw` for a model with `expected` objectives.
    pub fn for_dim(raw: &[f32], expected: usize) -> Result<Self, Error> {
        if raw.len() != expected {
            return Err(Error::PrefLength {
                expected,
                found: raw.len(),
            });
        }
        Self::new(raw)
    }

    /// The normalised weights.
    pub fn as_slice(&self) -> &[f32] {
        &self.values[..self.dim]
    }

    /// Number of objectives.
    pub fn dim(&self) -> usize {
        self.dim
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalises_and_rejects() {
        let p = Preference::new(&[2.0, 6.0]).unwrap();
        assert_eq!(p.as_slice(), &[0.25, 0.75]);
        // No model here: the error is the limit, not a model's dimension (issue 17).
        assert_eq!(
            Preference::new(&[]),
            Err(Error::PrefDimOutOfRange { found: 0, max: 16 })
        );
        let e = Preference::new(&[1.0; 17]).unwrap_err();
        assert_eq!(e, Error::PrefDimOutOfRange { found: 17, max: 16 });
        let text = format!("{e}");
        assert!(
            text.contains("17 entries") && text.contains("16 objectives"),
            "{text}"
        );
        assert!(!text.contains("model expects"), "{text}");
        assert!(Preference::new(&[1.0; 16]).is_ok());
        assert_eq!(
            Preference::new(&[0.5, f32::NAN]),
            Err(Error::PrefNonFinite { index: 1 })
        );
        assert_eq!(
            Preference::new(&[f32::INFINITY]),
            Err(Error::PrefNonFinite { index: 0 })
        );
        assert_eq!(
            Preference::new(&[0.5, -0.1]),
            Err(Error::PrefNegative { index: 1 })
        );
        assert_eq!(Preference::new(&[0.0, 0.0]), Err(Error::PrefZero));
        assert_eq!(Preference::new(&[-0.0, 0.0]), Err(Error::PrefZero));
        // Huge but finite entries do not overflow the sum.
        let p = Preference::new(&[f32::MAX, f32::MAX]).unwrap();
        assert_eq!(p.as_slice(), &[0.5, 0.5]);
        // 2¹²⁷ + 2¹²⁷ + 2¹²⁶ overflows f32; the shares are exact 0.4/0.4/0.2.
        let (p127, p126) = (f32::from_bits(254 << 23), f32::from_bits(253 << 23));
        let p = Preference::new(&[p127, p127, p126, 0.0]).unwrap();
        assert_eq!(p.as_slice(), &[0.4, 0.4, 0.2, 0.0]);
        // Subnormal entries still normalise.
        let p = Preference::new(&[1e-45, 0.0]).unwrap();
        assert_eq!(p.as_slice(), &[1.0, 0.0]);
        assert_eq!(
            Preference::for_dim(&[1.0, 0.0], 3),
            Err(Error::PrefLength {
                expected: 3,
                found: 2
            })
        );
    }
}

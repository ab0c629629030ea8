//! Linear scales, "nice" tick positions (steps of 1, 2 or 5 × 10^k, the
//! usual choice since Heckbert's *Nice numbers for graph labels*) and tick
//! labels precise enough to tell neighbouring ticks apart.

/// Maps data `lo..hi` to pixels `a..b` (b < a for an upward y axis).
#[derive(Clone, Copy, Debug)]
pub struct Scale {
    pub lo: f64,
    pub hi: f64,
    pub a: f64,
    pub b: f64,
}

impl Scale {
    /// A scale over the finite values of `values` (padded by 5 % so marks
    /// at the ends are not cut; a single value gets a unit-wide range).
    pub fn fit(values: impl IntoIterator<Item = f64>, a: f64, b: f64) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = if hi > lo {
            0.05 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1.0)
        };
        Scale {
            lo: lo - pad,
            hi: hi + pad,
            a,
            b,
        }
    }

    /// A scale over exactly `lo..hi`.
    pub fn exact(lo: f64, hi: f64, a: f64, b: f64) -> Self {
        Scale { lo, hi, a, b }
    }

    /// Pixel position of `v`.
    pub fn at(&self, v: f64) -> f64 {
        self.a + (v - self.lo) / (self.hi - self.lo) * (self.b - self.a)
    }

    /// About `target` nice ticks inside the range, with their labels.
    pub fn ticks(&self, target: usize) -> Vec<(f64, String)> {
        let span = self.hi - self.lo;
        if span.is_nan() || span <= 0.0 || !span.is_finite() {
            return Vec::new();
        }
        let step = nice_step(span / target.max(1) as f64);
        let first = (self.lo / step).ceil();
        let last = (self.hi / step).floor();
        let count = (last - first) as i64 + 1;
        if count <= 0 || count > 100 {
            return Vec::new();
        }
        (0..count)
            .map(|i| {
                let v = (first + i as f64) * step;
                (v, label(v, step))
            })
            .collect()
    }
}

/// The nice step (1, 2 or 5 × 10^k) nearest above `raw`.
pub fn nice_step(raw: f64) -> f64 {
    let k = raw.log10().floor();
    let base = 10f64.powf(k);
    let m = raw / base;
    let nice = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * base
}

/// `v` written with as many digits as the tick `step` needs; scientific
/// notation for large or tiny magnitudes (e.g. `7.5e31`).
pub fn label(v: f64, step: f64) -> String {
    if v == 0.0 || v.abs() < step * 1e-9 {
        return "0".into();
    }
    let mag = v.abs().max(step);
    if !(1e-3..1e5).contains(&mag) {
        let exp = mag.log10().floor() as i32;
        let digits = (exp as f64 - step.log10().floor()).max(0.0) as usize;
        let mantissa = v / 10f64.powi(exp);
        return format!("{mantissa:.digits$}e{exp}");
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// A value for captions and legends: 4 significant digits.
pub fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.3), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert!((nice_step(0.023) - 0.05).abs() < 1e-15);
        assert_eq!(nice_step(4.2e30), 5e30);
    }

    #[test]
    fn ticks_lie_inside_the_range_and_labels_tell_them_apart() {
        let s = Scale::exact(3271.0, 3464.0, 0.0, 100.0);
        let t = s.ticks(5);
        assert!(t.len() >= 3 && t.len() <= 8, "{t:?}");
        assert!(t.iter().all(|(v, _)| (3271.0..=3464.0).contains(v)));
        let labels: Vec<&String> = t.iter().map(|(_, l)| l).collect();
        assert_eq!(labels[0], "3300", "{labels:?}");
        let mut unique = labels.clone();
        unique.dedup();
        assert_eq!(unique.len(), labels.len());
        // Large values: scientific, still distinct.
        let t = Scale::exact(7.1e31, 8.3e31, 0.0, 1.0).ticks(5);
        let labels: Vec<String> = t.into_iter().map(|(_, l)| l).collect();
        // (span 1.2e31 / 5 → step 5e30)
        assert_eq!(labels, ["7.5e31", "8.0e31"]);
        assert!(labels.windows(2).all(|w| w[0] != w[1]), "{labels:?}");
        // Negative and fractional.
        let t = Scale::exact(-0.25, 0.25, 0.0, 1.0).ticks(5);
        let labels: Vec<String> = t.into_iter().map(|(_, l)| l).collect();
        assert_eq!(labels, ["-0.2", "-0.1", "0", "0.1", "0.2"]);
    }

    #[test]
    fn fit_pads_and_survives_constant_or_empty_data() {
        let s = Scale::fit([1.0, 1.0], 0.0, 10.0);
        assert!(s.lo < 1.0 && s.hi > 1.0);
        let s = Scale::fit([f64::NAN], 0.0, 10.0);
        assert!(s.lo < 0.0 && s.hi > 1.0);
        assert!((Scale::exact(0.0, 2.0, 10.0, 30.0).at(1.0) - 20.0).abs() < 1e-12);
    }
}

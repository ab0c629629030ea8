//! Validation shared by the environments: actions against their space and
//! caller buffers against the spec. Kept in one place so every env reports
//! bad input with the same wording.

use super::{Action, BoxSpace, EnvError};

/// Checks a discrete action against `n` actions and returns its index.
///
/// A continuous vector handed to a discrete env is rejected rather than
/// rounded: silently truncating `1.7` to `1` would hide a trainer bug.
pub fn discrete_index(env: &str, action: Action<'_>, n: usize) -> Result<usize, EnvError> {
    match action {
        Action::Discrete(i) if i < n => Ok(i),
        Action::Discrete(i) => Err(EnvError::BadAction {
            env: env.to_string(),
            message: format!("action {i} is out of range: expected 0..{n}"),
        }),
        Action::Continuous(v) => Err(EnvError::BadAction {
            env: env.to_string(),
            message: format!(
                "expected a discrete action index in 0..{n}, got a continuous vector of length {}",
                v.len()
            ),
        }),
    }
}

/// Checks a continuous action (length, no NaN) and writes it clipped to the
/// box bounds into `out` (which must have the box's dimension).
///
/// Clipping, not rejecting, out-of-bounds values follows Gymnasium practice:
/// Gaussian policies sample outside the box and the env is expected to cope.
pub fn clip_continuous(
    env: &str,
    action: Action<'_>,
    space: &BoxSpace,
    out: &mut [f64],
) -> Result<(), EnvError> {
    let Action::Continuous(values) = action else {
        return Err(EnvError::BadAction {
            env: env.to_string(),
            message: format!(
                "expected a continuous action of length {}, got a discrete index",
                space.dim()
            ),
        });
    };
    if values.len() != space.dim() {
        return Err(EnvError::BadAction {
            env: env.to_string(),
            message: format!(
                "action has length {}, expected {}",
                values.len(),
                space.dim()
            ),
        });
    }
    check_len(env, "action buffer", out.len(), space.dim())?;
    for (k, (&v, o)) in values.iter().zip(out.iter_mut()).enumerate() {
        if v.is_nan() {
            return Err(EnvError::BadAction {
                env: env.to_string(),
                message: format!("action component {k} is NaN"),
            });
        }
        *o = v.clamp(space.low[k], space.high[k]);
    }
    Ok(())
}

/// Checks that a caller-supplied buffer has the length the spec promises.
pub(crate) fn check_len(
    env: &str,
    what: &str,
    got: usize,
    expected: usize,
) -> Result<(), EnvError> {
    if got == expected {
        Ok(())
    } else {
        Err(EnvError::Other(format!(
            "{env}: {what} has {got} entries, expected {expected}"
        )))
    }
}

/// Rounds through `f32`: the reference environments build their
/// observations and rewards as float32 arrays, and reproducing that rounding
/// keeps our numbers identical to theirs (e.g. a treasure of 0.7 arrives as
/// 0.699999988079071).
#[inline]
pub(crate) fn as_f32(x: f64) -> f64 {
    x as f32 as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_range_is_enforced() {
        assert_eq!(discrete_index("e", Action::Discrete(3), 4), Ok(3));
        assert!(matches!(
            discrete_index("e", Action::Discrete(4), 4),
            Err(EnvError::BadAction { .. })
        ));
        assert!(matches!(
            discrete_index("e", Action::Continuous(&[1.0]), 4),
            Err(EnvError::BadAction { .. })
        ));
    }

    #[test]
    fn continuous_actions_are_clipped_and_nan_rejected() {
        let space = BoxSpace::uniform(2, -1.0, 1.0);
        let mut out = [0.0; 2];
        clip_continuous("e", Action::Continuous(&[3.0, -0.5]), &space, &mut out).unwrap();
        assert_eq!(out, [1.0, -0.5]);
        let nan = clip_continuous("e", Action::Continuous(&[f64::NAN, 0.0]), &space, &mut out);
        assert!(matches!(nan, Err(EnvError::BadAction { .. })));
        let short = clip_continuous("e", Action::Continuous(&[0.0]), &space, &mut out);
        assert!(matches!(short, Err(EnvError::BadAction { .. })));
        let discrete = clip_continuous("e", Action::Discrete(0), &space, &mut out);
        assert!(matches!(discrete, Err(EnvError::BadAction { .. })));
    }

    #[test]
    fn f32_rounding_matches_float32() {
        assert_eq!(as_f32(0.7), 0.699999988079071);
        assert_eq!(as_f32(-1.0), -1.0);
    }
}

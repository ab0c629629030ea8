//! The nine Building-9d rewards: comfort, energy and ramping for each of
//! three floors, exactly as `BuildingEnv_9d.default_reward_function`
//! defines them (higher is better for all nine).
//!
//! Floors are fixed index ranges of the height-sorted zones (the reference
//! slices `[0:9]`, `[9:16]`, `[16:]`), not the geometric layers.

use std::ops::Range;

/// Zone index ranges of the three floors (bottom, middle, top).
pub(crate) const FLOORS: [Range<usize>; 3] = [0..9, 9..16, 16..23];
/// Number of objectives: 3 kinds × 3 floors.
pub(crate) const N_OBJECTIVES: usize = 9;

/// Objective names in the reference's reward order.
pub(crate) const OBJECTIVE_NAMES: [&str; N_OBJECTIVES] = [
    "comfort_f0",
    "comfort_f1",
    "comfort_f2",
    "energy_f0",
    "energy_f1",
    "energy_f2",
    "ramp_f0",
    "ramp_f1",
    "ramp_f2",
];

/// Allowed deviation scale of the reference, °C (and action units ×20).
const SCALE: f64 = 20.0;

fn l1(values: &[f64]) -> f64 {
    values.iter().map(|v| v.abs()).sum()
}

/// Per-floor L1 norms of the two previous actions: the ramp objective of
/// step t compares ‖a_{t−1}‖₁ with ‖a_{t−2}‖₁ (the reference reads its action
/// history *before* appending the current action).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct RampHistory {
    last: [f64; 3],
    before_last: [f64; 3],
    count: usize,
}

impl RampHistory {
    /// Records the (clipped) action of the step just taken.
    pub fn push(&mut self, action: &[f64]) {
        self.before_last = self.last;
        for (k, floor) in FLOORS.iter().enumerate() {
            self.last[k] = l1(&action[floor.clone()]);
        }
        self.count += 1;
    }
}

/// Writes the nine rewards, rounded through `f32` like the reference's
/// `np.array(..., dtype=np.float32)`.
///
/// * `comfort_k = (20·n_k − Σ_{i∈k} |T_i − target|) / 20`, with the new zone
///   temperatures *before* the observation clipping;
/// * `energy_k = (20·n_k − Σ_{i∈k} |a_i|) / 20`;
/// * `ramp_k = n_k − | ‖a_{t−1,k}‖₁ − ‖a_{t−2,k}‖₁ |`, and 0 for the first two
///   steps of an episode.
pub(crate) fn rewards(
    new_temps: &[f64],
    target: f64,
    action: &[f64],
    history: &RampHistory,
    out: &mut [f64],
) {
    for (k, floor) in FLOORS.iter().enumerate() {
        let n_k = floor.len() as f64;
        let error: f64 = new_temps[floor.clone()]
            .iter()
            .map(|t| (t - target).abs())
            .sum();
        out[k] = (SCALE * n_k - error) / SCALE;
        out[3 + k] = (SCALE * n_k - l1(&action[floor.clone()])) / SCALE;
        out[6 + k] = if history.count >= 2 {
            n_k - (history.last[k] - history.before_last[k]).abs()
        } else {
            0.0
        };
    }
    for r in out.iter_mut() {
        *r = *r as f32 as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crafted_step_matches_hand_computation() {
        // Temperatures: floor 0 all 21 (error 9), floor 1 all 18 (error 14),
        // floor 2 at target except zone 16 at 25 (error 5).
        let mut temps = [20.0; 23];
        temps[..9].fill(21.0);
        temps[9..16].fill(18.0);
        temps[16] = 25.0;
        // Action: floor 0 all 0.5 (‖·‖₁ 4.5), floor 1 all −1 (7), floor 2 0.
        let mut action = [0.0; 23];
        action[..9].fill(0.5);
        action[9..16].fill(-1.0);
        let mut history = RampHistory::default();
        let mut out = [0.0; 9];
        rewards(&temps, 20.0, &action, &history, &mut out);
        assert_eq!(
            &out[..6],
            &[8.55, 6.3, 6.75, 8.775, 6.65, 7.0].map(|x: f64| x as f32 as f64)
        );
        assert_eq!(&out[6..], &[0.0; 3], "no ramp before two actions exist");

        history.push(&action); // a_{t-2}: norms 4.5, 7, 0
        let mut second = [0.0; 23];
        second[..9].fill(0.25); // 2.25
        second[16..].fill(0.1); // 0.7 (up to rounding)
        history.push(&second); // a_{t-1}
        rewards(&temps, 20.0, &action, &history, &mut out);
        let f2_norm: f64 = second[16..].iter().map(|v: &f64| v.abs()).sum();
        // 9 − |2.25 − 4.5|, 7 − |0 − 7|, 7 − |0.7 − 0|.
        let expected = [6.75, 0.0, 7.0 - f2_norm].map(|x| x as f32 as f64);
        assert_eq!(&out[6..], &expected);
    }

    #[test]
    fn rewards_are_f32_values() {
        let temps = [20.1; 23];
        let action = [0.3; 23];
        let mut out = [0.0; 9];
        rewards(&temps, 20.0, &action, &RampHistory::default(), &mut out);
        assert!(out.iter().all(|&r| r == r as f32 as f64));
        // (180 − 9·0.1)/20 = 8.955 is not an f32: the rounding is visible.
        assert_eq!(out[0], 8.955f32 as f64);
        assert_ne!(out[0], 8.955);
    }
}

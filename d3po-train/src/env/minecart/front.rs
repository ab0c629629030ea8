//! The approximate Pareto front of Minecart, after MO-Gymnasium 1.3.2's
//! `Minecart.pareto_front(gamma, symmetric)`.
//!
//! For each mine, plus a "virtual" empty mine just outside the base (the
//! do-nothing-useful trips), it enumerates rational action patterns:
//! turn left until facing the mine, an accelerate/coast pattern that covers
//! the distance, brake, turn around, mine `k` times (`k` up to what fills
//! the cart on average), and the same pattern home (`symmetric`) or any
//! pattern home. A pattern's return is its fuel per step plus, on its last
//! step, the expected ore (means of the truncated normals, scaled to the
//! capacity), discounted by `γ^t`. The front is the non-dominated subset.
//! It is an approximation: the real dynamics (walls, exact arrival) are not
//! simulated, exactly as in the reference.

use super::rules::{
    ACCELERATION, ACT_ACCEL, ACT_BRAKE, ACT_LEFT, ACT_MINE, ACT_NONE, BASE_RADIUS, CAPACITY,
    FUEL_ACC, FUEL_IDLE, FUEL_MINE, MINE_RADIUS, MineConfig, ROTATION,
};
use crate::dominance::non_dominated_points;

/// Standard normal CDF, computed as SciPy's `ndtr` does (erf near 0, erfc in
/// the tails) so the tails keep their relative precision.
fn normal_cdf(x: f64) -> f64 {
    let t = x * std::f64::consts::FRAC_1_SQRT_2;
    let z = t.abs();
    if z < std::f64::consts::FRAC_1_SQRT_2 {
        0.5 + 0.5 * libm::erf(t)
    } else {
        let y = 0.5 * libm::erfc(z);
        if t > 0.0 { 1.0 - y } else { y }
    }
}

fn normal_pdf(x: f64) -> f64 {
    (-x * x / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Mean of `N(mean, std)` truncated to `[0, ∞)` (the mined amount is
/// `max(0, sample)` in the env, and the reference uses this mean for it;
/// strictly, clipping at 0 gives a smaller mean, but we follow the reference).
/// `std = 0` gives `mean`; a NaN result counts as 0, as in the reference.
pub(crate) fn truncated_mean(mean: f64, std: f64) -> f64 {
    if std == 0.0 {
        return mean;
    }
    let a = (0.0 - mean) / std;
    // Upper bound +∞: Φ(b) = 1, φ(b) = 0.
    let m = mean + (normal_pdf(a) - 0.0) / (1.0 - normal_cdf(a)) * std;
    if m.is_nan() { 0.0 } else { m }
}

/// A partial drive towards a mine: current speed, distance left, actions.
struct Partial {
    speed: f64,
    dist: f64,
    actions: Vec<usize>,
}

/// All accelerate/coast patterns that first cover `distance` (each starts
/// with one acceleration), in the reference's depth-first order.
fn drive_patterns(distance: f64, fs: usize, incremental: bool) -> Vec<Vec<usize>> {
    let f = fs as f64;
    let first_move = if incremental {
        (fs * (fs + 1)) as f64 / 2.0 * ACCELERATION
    } else {
        ACCELERATION * f * f
    };
    let mut stack = vec![Partial {
        speed: ACCELERATION * f,
        dist: distance - first_move,
        actions: vec![ACT_ACCEL],
    }];
    let mut done = Vec::new();
    while let Some(p) = stack.pop() {
        // Accelerate once more: distance of the sub-steps at growing speed.
        let speed = p.speed + ACCELERATION * f;
        let n = speed / ACCELERATION;
        let movement =
            n * (n + 1.0) / 2.0 * ACCELERATION - (n - f) * ((n - f) + 1.0) / 2.0 * ACCELERATION;
        let mut with_accel = p.actions.clone();
        with_accel.push(ACT_ACCEL);
        if p.dist - movement <= 0.0 {
            done.push(with_accel);
        } else {
            stack.push(Partial {
                speed,
                dist: p.dist - movement,
                actions: with_accel,
            });
        }
        // Coast at the current speed.
        let dist = p.dist - p.speed * f;
        let mut with_none = p.actions;
        with_none.push(ACT_NONE);
        if dist <= 0.0 {
            done.push(with_none);
        } else {
            stack.push(Partial {
                speed: p.speed,
                dist,
                actions: with_none,
            });
        }
    }
    done
}

/// Fuel cost of one step of `action`.
fn fuel(action: usize, fs: usize) -> f64 {
    let extra = match action {
        ACT_MINE => FUEL_MINE,
        ACT_ACCEL => FUEL_ACC,
        _ => 0.0,
    };
    (extra + FUEL_IDLE) * fs as f64
}

/// See the module documentation.
pub fn pareto_front(
    mines: &[MineConfig],
    fs: usize,
    incremental: bool,
    gamma: f64,
    symmetric: bool,
) -> Vec<[f64; 3]> {
    let corner = (BASE_RADIUS * BASE_RADIUS / 2.0).sqrt();
    let virtual_mine = MineConfig {
        pos: [corner, corner],
        ore: [(0.0, 0.0); 2],
    };
    let turn_around = 180 / (ROTATION as usize * fs);
    let mut returns: Vec<[f64; 3]> = Vec::new();
    for m in mines.iter().chain(std::iter::once(&virtual_mine)) {
        let distance =
            (m.pos[0] * m.pos[0] + m.pos[1] * m.pos[1]).sqrt() - MINE_RADIUS - BASE_RADIUS / 2.0;
        // Signed angle from the mine's direction to the start heading (1, 1).
        let det = m.pos[0] * 1.0 - m.pos[1] * 1.0;
        let dot = m.pos[0] * 1.0 + m.pos[1] * 1.0;
        let angle = det.atan2(dot).to_degrees();
        let rotations = (angle.abs() / (ROTATION * fs as f64)).ceil() as usize;
        let drives = drive_patterns(distance, fs, incremental);
        let means = m.ore.map(|(mu, sd)| truncated_mean(mu, sd) * fs as f64);
        let mean_sum = means[0] + means[1];
        let max_mines = if mean_sum == 0.0 {
            0
        } else {
            (CAPACITY / mean_sum).ceil() as usize
        };
        let mut emit = |pattern: Vec<usize>| {
            let k = pattern.iter().filter(|&&a| a == ACT_MINE).count() as f64;
            let mut ret = [0.0; 3];
            for (t, &a) in pattern.iter().enumerate() {
                ret[2] += gamma.powf(t as f64) * fuel(a, fs);
            }
            let last = gamma.powf((pattern.len() - 1) as f64);
            let fill = (mean_sum * k / CAPACITY).max(1.0);
            ret[0] += last * (means[0] * k / fill);
            ret[1] += last * (means[1] * k / fill);
            returns.push(ret);
        };
        let head = vec![ACT_LEFT; rotations];
        for out in &drives {
            let backs: Vec<&Vec<usize>> = if symmetric {
                vec![out]
            } else {
                drives.iter().collect()
            };
            if max_mines > 0 {
                for k in 1..=max_mines {
                    for back in &backs {
                        let mut p = head.clone();
                        p.extend(out);
                        p.push(ACT_BRAKE);
                        p.extend(std::iter::repeat_n(ACT_LEFT, turn_around));
                        p.extend(std::iter::repeat_n(ACT_MINE, k));
                        p.extend(back.iter());
                        emit(p);
                    }
                }
            } else {
                for back in &backs {
                    let mut p = head.clone();
                    p.extend(out);
                    p.extend(std::iter::repeat_n(ACT_LEFT, turn_around));
                    p.push(ACT_NONE);
                    p.extend(&back[1..]);
                    emit(p);
                }
            }
        }
    }
    non_dominated_points(&returns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncated_means_match_scipy() {
        // `Mine.distribution_means()` of mine_config.json printed by
        // MO-Gymnasium 1.3.2 / SciPy 1.17.
        assert!((truncated_mean(0.2, 0.05) - 0.20000669172322344).abs() < 1e-15);
        assert!((truncated_mean(0.0, 0.05) - 0.03989422804014327).abs() < 1e-15);
        assert!((truncated_mean(0.15, 0.05) - 0.15022189195210628).abs() < 1e-15);
        assert!((truncated_mean(0.1, 0.05) - 0.1027623931339495).abs() < 1e-15);
        assert_eq!(truncated_mean(0.2, 0.0), 0.2);
    }
}

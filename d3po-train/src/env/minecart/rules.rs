//! The rules both the simulation and its known front are built on: the
//! actions, the cart's constants and the mine configurations of
//! MO-Gymnasium 1.3.2's `mine_config.json` / `mine_config_det.json`.

pub(super) const ACT_MINE: usize = 0;
pub(super) const ACT_LEFT: usize = 1;
pub(super) const ACT_RIGHT: usize = 2;
pub(super) const ACT_ACCEL: usize = 3;
pub(super) const ACT_BRAKE: usize = 4;
pub(super) const ACT_NONE: usize = 5;
pub(super) const ACTIONS: usize = 6;

pub(super) const ROTATION: f64 = 10.0;
pub(super) const ACCELERATION: f64 = 0.0075;
pub(super) const DECELERATION: f64 = 1.0;
pub(super) const MAX_SPEED: f64 = 1.0;
pub(super) const EPS_SPEED: f64 = 0.001;
pub(super) const MINE_RADIUS: f64 = 0.14;
pub(super) const BASE_RADIUS: f64 = 0.15;
pub(super) const FUEL_MINE: f64 = -0.05;
pub(super) const FUEL_ACC: f64 = -0.025;
pub(super) const FUEL_IDLE: f64 = -0.005;
/// Cart capacity (sum of both ores) in the shipped configurations.
pub const CAPACITY: f64 = 1.5;
pub(super) const ORES: usize = 2;

/// One mine: position and, per ore, the normal distribution `(μ, σ)` whose
/// non-negative part is mined per sub-step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MineConfig {
    /// Position in the unit square.
    pub pos: [f64; 2],
    /// `(mean, std)` per ore.
    pub ore: [(f64, f64); ORES],
}

const fn mine(x: f64, y: f64, a: (f64, f64), b: (f64, f64)) -> MineConfig {
    MineConfig {
        pos: [x, y],
        ore: [a, b],
    }
}

/// `mine_config.json`: five mines along two edges, σ = 0.05.
pub const MINES: [MineConfig; 5] = [
    mine(0.16, 0.84, (0.2, 0.05), (0.0, 0.05)),
    mine(0.5, 0.84, (0.15, 0.05), (0.1, 0.05)),
    mine(0.84, 0.84, (0.2, 0.05), (0.2, 0.05)),
    mine(0.84, 0.5, (0.1, 0.05), (0.15, 0.05)),
    mine(0.84, 0.16, (0.0, 0.05), (0.2, 0.05)),
];

/// `mine_config_det.json`: the same mines with σ = 0.
pub const MINES_DETERMINISTIC: [MineConfig; 5] = [
    mine(0.16, 0.84, (0.2, 0.0), (0.0, 0.0)),
    mine(0.5, 0.84, (0.15, 0.0), (0.1, 0.0)),
    mine(0.84, 0.84, (0.2, 0.0), (0.2, 0.0)),
    mine(0.84, 0.5, (0.1, 0.0), (0.15, 0.0)),
    mine(0.84, 0.16, (0.0, 0.0), (0.2, 0.0)),
];

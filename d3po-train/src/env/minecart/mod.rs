//! Minecart (`minecart-v0`, `minecart-deterministic-v0`).
//!
//! Semantics of MO-Gymnasium 1.3.2 (`envs/minecart`, after Abels et al.
//! 2019) with its default `mine_config.json` (deterministic variant:
//! `mine_config_det.json`, the same mines with zero spread). A cart starts
//! in the base at the corner (0, 0) of the unit square, heading 45°, and
//! must fetch two ores from five mines and come back, spending fuel.
//!
//! * Actions: 0 mine, 1 left (−10°), 2 right (+10°), 3 accelerate (+0.0075),
//!   4 brake (speed → 0), 5 none. Each action is repeated `frame_skip` = 4
//!   times (sub-steps); a sub-step applies the action, moves the cart and
//!   checks the base. Once the cart is back in the base (distance < 0.15)
//!   after having left it, the episode terminates; the remaining sub-steps
//!   still apply the action's own effect (a turn, say) but do not move.
//! * Mining works only at rest (speed < 0.001) within 0.14 of the nearest
//!   mine: each sub-step draws `max(0, N(μ, σ))` per ore, scaled down to
//!   the room left in the cart (capacity 1.5).
//! * Reward (float32) `[ore 1 sold, ore 2 sold, fuel]`: ores are the cart's
//!   content when it returns; fuel is `−0.005·4` per step, plus `−0.025·4`
//!   when accelerating or `−0.05·4` when mining.
//! * Observation (float32) `[x, y, speed, sin θ, cos θ, ore1/1.5, ore2/1.5]`,
//!   declared bounds `[−1, 1]^7`. Hitting a wall clips the position, turns
//!   the cart 10° along it and makes the speed the distance actually moved.
//! * Registered with `max_episode_steps=1000`.
//!
//! Deviation: the reference draws mining amounts from NumPy's *global*
//! generator (`scipy.stats.norm.rvs`), so `reset(seed=…)` does not make its
//! episodes reproducible; here they come from the env's own seeded generator.
//! The image observation (`minecart-rgb-v0`) is not provided.

pub mod front;
mod rules;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::checks::{as_f32, check_len, discrete_index};
use super::seeding;
use super::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};
use rules::{
    ACCELERATION, ACT_ACCEL, ACT_BRAKE, ACT_LEFT, ACT_MINE, ACT_RIGHT, ACTIONS, BASE_RADIUS,
    DECELERATION, EPS_SPEED, FUEL_ACC, FUEL_IDLE, FUEL_MINE, MAX_SPEED, MINE_RADIUS, ORES,
    ROTATION,
};

pub use rules::{CAPACITY, MINES, MINES_DETERMINISTIC, MineConfig};

fn magnitude(v: [f64; 2]) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

/// The reference's `clip`: bounds win ties, values inside pass unchanged.
fn clip(v: f64, lo: f64, hi: f64) -> f64 {
    if v <= lo {
        lo
    } else if v >= hi {
        hi
    } else {
        v
    }
}

#[derive(Clone, Copy, Debug)]
struct Cart {
    pos: [f64; 2],
    speed: f64,
    /// Degrees; integer-valued, not always in [0, 360) after wall slides.
    angle: f64,
    content: [f64; ORES],
    departed: bool,
}

impl Cart {
    const HOME: Cart = Cart {
        pos: [0.0, 0.0],
        speed: 0.0,
        angle: 45.0,
        content: [0.0; ORES],
        departed: false,
    };

    fn accelerate(&mut self, acceleration: f64) {
        self.speed = clip(self.speed + acceleration, 0.0, MAX_SPEED);
    }

    fn rotate(&mut self, degrees: f64) {
        // Python's float `%` has the sign of the divisor, like rem_euclid.
        self.angle = (self.angle + degrees).rem_euclid(360.0);
    }

    /// Moves by one sub-step, sliding along walls.
    fn advance(&mut self) {
        if self.speed < EPS_SPEED {
            return;
        }
        // `angle·π/180` in this order, as the reference writes it.
        let rad = self.angle * std::f64::consts::PI / 180.0;
        let (vx, vy) = (self.speed * rad.cos(), self.speed * rad.sin());
        let [x, y] = self.pos;
        // Against a side wall while moving along it: turn towards the wall's direction.
        if y != 0.0 && y != 1.0 && !(-EPS_SPEED..=EPS_SPEED).contains(&vy) {
            if x == 1.0 && vx > 0.0 {
                self.angle += ROTATION.copysign(vy);
            }
            if x == 0.0 && vx < 0.0 {
                self.angle -= ROTATION.copysign(vy);
            }
        }
        if x != 0.0 && x != 1.0 && !(-EPS_SPEED..=EPS_SPEED).contains(&vx) {
            if y == 1.0 && vy > 0.0 {
                self.angle -= ROTATION.copysign(vx);
            }
            if y == 0.0 && vy < 0.0 {
                self.angle += ROTATION.copysign(vx);
            }
        }
        self.pos = [clip(x + vx, 0.0, 1.0), clip(y + vy, 0.0, 1.0)];
        self.speed = magnitude([x - self.pos[0], y - self.pos[1]]);
    }
}

/// The minecart environment.
#[derive(Debug)]
pub struct Minecart {
    spec: EnvSpec,
    rng: ChaCha8Rng,
    mines: &'static [MineConfig; 5],
    frame_skip: usize,
    incremental_frame_skip: bool,
    cart: Cart,
    active: bool,
}

impl Minecart {
    /// Builds `minecart-v0` (`deterministic = false`) or
    /// `minecart-deterministic-v0`, with the given frame skip (≥ 1; the
    /// registered 4) and skip mode (`incremental`: repeat the action
    /// sub-step by sub-step, the registered default; otherwise apply it
    /// once, `frame_skip` times as strong).
    pub fn new(
        deterministic: bool,
        frame_skip: usize,
        incremental: bool,
    ) -> Result<Self, EnvError> {
        let id = if deterministic {
            "minecart-deterministic-v0"
        } else {
            "minecart-v0"
        };
        if frame_skip == 0 {
            return Err(EnvError::BadOption {
                env: id.to_string(),
                message: "frame_skip=0: must be at least 1".into(),
            });
        }
        Ok(Minecart {
            spec: EnvSpec {
                id: id.to_string(),
                obs_space: BoxSpace::uniform(7, -1.0, 1.0),
                action_space: ActionSpace::Discrete { n: ACTIONS },
                objectives: vec!["ore1".into(), "ore2".into(), "fuel".into()],
                // The D3PO paper, App. I (morl-baselines' examples use [0, 0, -200]).
                ref_point: vec![-1.0, -1.0, -200.0],
                // The D3PO paper, App. I (morl-baselines' examples use 0.98).
                gamma: 0.99,
                max_episode_steps: None,
                clips_actions: true,
            },
            rng: seeding::unseeded(),
            mines: if deterministic {
                &MINES_DETERMINISTIC
            } else {
                &MINES
            },
            frame_skip,
            incremental_frame_skip: incremental,
            cart: Cart::HOME,
            active: false,
        })
    }

    /// Builds from options `frame_skip` (default 4) and
    /// `incremental_frame_skip` (default true; the reference spells this
    /// keyword `incremental_frane_skip`).
    pub fn from_options(deterministic: bool, mut options: EnvOptions) -> Result<Self, EnvError> {
        let id = if deterministic {
            "minecart-deterministic-v0"
        } else {
            "minecart-v0"
        };
        let frame_skip = options.take_u64(id, "frame_skip", 4)?;
        let incremental = options.take_bool(id, "incremental_frame_skip", true)?;
        options.finish(id, &["frame_skip", "incremental_frame_skip"])?;
        let frame_skip = usize::try_from(frame_skip).map_err(|_| EnvError::BadOption {
            env: id.to_string(),
            message: format!("frame_skip={frame_skip} is too large"),
        })?;
        Minecart::new(deterministic, frame_skip, incremental)
    }

    /// The mines of this variant.
    pub fn mines(&self) -> &'static [MineConfig; 5] {
        self.mines
    }

    /// The approximate Pareto front of MO-Gymnasium's `pareto_front(gamma,
    /// symmetric)`: returns of the rational "turn, drive, brake, turn back,
    /// mine k times, drive home" action patterns to each mine, with expected
    /// (truncated-normal mean) ore amounts. See [`front`].
    pub fn pareto_front(&self, gamma: f64, symmetric: bool) -> Vec<[f64; 3]> {
        front::pareto_front(
            self.mines,
            self.frame_skip,
            self.incremental_frame_skip,
            gamma,
            symmetric,
        )
    }

    /// Mines once (one sub-step); does nothing unless at rest next to a mine.
    fn mine(&mut self) {
        if self.cart.speed >= EPS_SPEED {
            return;
        }
        let distance =
            |m: &MineConfig| magnitude([self.cart.pos[0] - m.pos[0], self.cart.pos[1] - m.pos[1]]);
        // The first of equally near mines, like Python's `min`.
        let mut nearest = &self.mines[0];
        for m in &self.mines[1..] {
            if distance(m) < distance(nearest) {
                nearest = m;
            }
        }
        if distance(nearest) > MINE_RADIUS {
            return;
        }
        let free = CAPACITY - (self.cart.content[0] + self.cart.content[1]);
        let mut mined = [0.0; ORES];
        for (amount, &(mean, std)) in mined.iter_mut().zip(&nearest.ore) {
            let z: f64 = self.rng.sample(StandardNormal);
            *amount = (mean + std * z).max(0.0);
        }
        let total = mined[0] + mined[1];
        if total > free {
            let scale = free / total;
            mined = mined.map(|m| m * scale);
        }
        for (c, m) in self.cart.content.iter_mut().zip(mined) {
            *c += m;
        }
    }

    fn write_obs(&self, obs: &mut [f64]) {
        // `math.radians`, i.e. angle·(π/180): a different rounding from `advance`.
        let rad = self.cart.angle * (std::f64::consts::PI / 180.0);
        obs[0] = as_f32(self.cart.pos[0]);
        obs[1] = as_f32(self.cart.pos[1]);
        obs[2] = as_f32(self.cart.speed);
        obs[3] = as_f32(rad.sin());
        obs[4] = as_f32(rad.cos());
        obs[5] = as_f32(self.cart.content[0] / CAPACITY);
        obs[6] = as_f32(self.cart.content[1] / CAPACITY);
    }
}

impl MoEnv for Minecart {
    fn known_front(&self, gamma: f64) -> Option<Vec<Vec<f64>>> {
        Some(
            self.pareto_front(gamma, true)
                .iter()
                .map(|p| p.to_vec())
                .collect(),
        )
    }

    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        check_len(&self.spec.id, "observation buffer", obs.len(), 7)?;
        seeding::reseed(&mut self.rng, seed);
        self.cart = Cart::HOME;
        self.active = true;
        self.write_obs(obs);
        Ok(())
    }

    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError> {
        if !self.active {
            return Err(EnvError::NeedsReset {
                env: self.spec.id.clone(),
            });
        }
        let a = discrete_index(&self.spec.id, action, ACTIONS)?;
        check_len(&self.spec.id, "observation buffer", obs.len(), 7)?;
        check_len(&self.spec.id, "reward buffer", reward.len(), 3)?;
        let fs = self.frame_skip as f64;
        // float32 arithmetic, as the reference accumulates into a float32 array.
        let mut fuel = (FUEL_IDLE * fs) as f32;
        if a == ACT_ACCEL {
            fuel += (FUEL_ACC * fs) as f32;
        } else if a == ACT_MINE {
            fuel += (FUEL_MINE * fs) as f32;
        }
        let mut sold = [0.0f64; ORES];
        let (repeats, strength) = if self.incremental_frame_skip {
            (self.frame_skip, 1)
        } else {
            (1, self.frame_skip)
        };
        let mut end = false;
        for _ in 0..repeats {
            match a {
                ACT_LEFT => self.cart.rotate(-ROTATION * strength as f64),
                ACT_RIGHT => self.cart.rotate(ROTATION * strength as f64),
                ACT_ACCEL => self.cart.accelerate(ACCELERATION * strength as f64),
                ACT_BRAKE => self.cart.accelerate(-DECELERATION * strength as f64),
                ACT_MINE => (0..strength).for_each(|_| self.mine()),
                _ => {}
            }
            if end {
                break;
            }
            (0..strength).for_each(|_| self.cart.advance());
            if magnitude(self.cart.pos) < BASE_RADIUS {
                if self.cart.departed {
                    end = true;
                    sold = self.cart.content;
                    self.cart.content = [0.0; ORES];
                }
            } else {
                self.cart.departed = true;
            }
        }
        reward[0] = as_f32(sold[0]);
        reward[1] = as_f32(sold[1]);
        reward[2] = f64::from(fuel);
        self.active = !end;
        self.write_obs(obs);
        Ok(StepInfo {
            terminated: end,
            truncated: false,
        })
    }
}

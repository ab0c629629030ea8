//! `building-9d`: HVAC control of a large office building (23 zones) with
//! nine objectives, a native port of C-MORL's `BuildingEnv_9d` (itself from
//! SustainGym's BEAR). See `docs/BUILDING9D.md` for the model, the data
//! provenance and every reproduced quirk of the reference.
//!
//! * Observation (29, in [0, 1]): 23 zone temperatures, outdoor temperature,
//!   normalised GHI, ground temperature, occupant power/1000, carbon
//!   intensity, electricity price — each clipped to the reference's bounds
//!   and min-max scaled.
//! * Action (23, Box[-1, 1]): HVAC power per zone as a fraction of 8 kW
//!   (negative cools). By default components outside [-1, 1] (±∞ included)
//!   are clipped before they reach the dynamics *and* the energy/ramp
//!   rewards: a deployed controller cannot ask for more than the plant has.
//!   `clip_actions=false` gives the reference's semantics instead (C-MORL
//!   passes any finite action through; the paper's numbers were obtained
//!   that way). A wrong length, a NaN (or, unclipped, an infinite) component
//!   or a discrete action is a `BadAction` error and leaves the episode
//!   untouched.
//! * Reward (9): comfort, energy and ramping for each of three floors.
//! * 480 hourly steps from a start hour drawn uniformly in 1..=200; the
//!   last step reports terminated and truncated together, and stepping on
//!   without a reset is a `NeedsReset` error (the reference would silently
//!   run past its episode).
//! * Stepping is allocation-free (fixed-size arrays; buffers preallocated
//!   at construction).
//!
//! Options: `start_hour=H` (fixed start, 0..=264), `weather_noise=true|false`
//! (the per-reset N(0, 0.02) noise on the carbon and price signals),
//! `initial_temp=T` (°C, the reference's `T_initial` reset option; default
//! 20), `clip_actions=true|false` (default true, see above).

mod data;
mod linalg;
mod objectives;
mod thermal;

#[cfg(test)]
mod tests;

use std::sync::{Arc, OnceLock};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::{
    Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo, seeding,
};
use objectives::{N_OBJECTIVES, OBJECTIVE_NAMES, RampHistory};
use thermal::{INPUT_GROUND, INPUT_HVAC, INPUT_OCCUPANCY, INPUT_OUTDOOR, TIME_STEP};

/// Registry id.
pub const ENV_ID: &str = "building-9d";
/// Number of thermal zones (= action dimension).
pub const N_ZONES: usize = 23;
/// Observation dimension.
pub const OBS_DIM: usize = N_ZONES + 6;
/// Episode length in hourly steps.
pub const EPISODE_STEPS: usize = 480;
/// Random start hours are drawn uniformly from this range (Python's
/// `random.randint(1, 200)`, both ends included).
pub const START_HOURS: std::ops::RangeInclusive<usize> = 1..=200;
/// Comfort set point and default initial temperature, °C.
pub const TARGET_TEMP: f64 = 20.0;
/// Zones (state indices) of the three reward "floors" (index ranges, see docs/BUILDING9D.md).
pub const REWARD_FLOORS: [std::ops::Range<usize>; 3] = objectives::FLOORS;
/// Standard deviation of the per-reset carbon/price noise.
pub const SIGNAL_NOISE_STD: f64 = 0.02;

/// Inputs of the thermal model: occupancy, ground, outdoor, 23 HVAC, solar.
const N_INPUTS: usize = N_ZONES + 4;
const SOLAR_INPUT: usize = INPUT_HVAC + N_ZONES;

/// Bounds the reference clips its state to before scaling to [0, 1].
const STATE_LOW: [f64; 6] = [-40.0, 0.0, -40.0, -1.0, 0.0, 0.0];
const STATE_HIGH: [f64; 6] = [40.0, 1.0, 40.0, 1.0, 1.0, 1.0];
const ZONE_TEMP_LOW: f64 = 0.0;
const ZONE_TEMP_HIGH: f64 = 40.0;

/// Activity level of occupants, W/person (`activity_sch` default).
const OCCUPANT_ACTIVITY: f64 = 120.0;

/// Occupant power (W) at mean indoor temperature `t` (°C): the reference's
/// polynomial in activity `m` and `t` (BEAR's OCCU_COEF1..8), evaluated in
/// its left-to-right order. It reaches only the observation.
fn occupant_power(t: f64) -> f64 {
    let m = OCCUPANT_ACTIVITY;
    let (m2, t2) = (m * m, t * t);
    6.461927 + 0.946892 * m + 0.0000255737 * m2 - 0.0627909 * t * m + 0.0000589172 * t * m2
        - 0.19855 * t2
        + 0.000940018 * t2 * m
        - 0.00000149532 * t2 * m2
}

/// A zone's axis-aligned box (m), from the EnergyPlus zone table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ZonePlan {
    /// EnergyPlus zone name.
    pub name: String,
    /// `[min, max]` along x.
    pub x: [f64; 2],
    /// `[min, max]` along y.
    pub y: [f64; 2],
    /// `[min, max]` along z (height).
    pub z: [f64; 2],
}

/// Everything derived once from the embedded data and shared by all
/// instances: the discrete model and the hourly exogenous series.
struct Prepared {
    zone_names: Vec<String>,
    zone_plans: Vec<ZonePlan>,
    /// `N_ZONES × N_ZONES`, row-major.
    a_d: [f64; N_ZONES * N_ZONES],
    /// `N_ZONES × N_INPUTS`, row-major.
    b_d: [f64; N_ZONES * N_INPUTS],
    out_temp: Vec<f64>,
    ghi: Vec<f64>,
    ground_monthly: [f64; 12],
    carbon_hourly: [f64; 24],
    price_hourly: [f64; 24],
}

impl Prepared {
    fn build() -> Result<Prepared, EnvError> {
        let data = data::embedded()?;
        if data.zones.len() != N_ZONES {
            return Err(EnvError::Other(format!(
                "{ENV_ID}: embedded data has {} zones, expected {N_ZONES}",
                data.zones.len()
            )));
        }
        let model = thermal::rc_model(&data);
        let (a_d, b_d) = thermal::discretise(&model, TIME_STEP).ok_or_else(|| {
            EnvError::Other(format!("{ENV_ID}: thermal model cannot be discretised"))
        })?;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&a_d.data) || !finite(&b_d.data) {
            return Err(EnvError::Other(format!(
                "{ENV_ID}: non-finite model matrices"
            )));
        }
        // GHI normalised as the reference does: (g/(|TZ|/60)) / (max/(|TZ|/60)).
        let tz_scale = data.timezone_hours.abs() / 60.0;
        let ghi_max = data.ghi_year_max / tz_scale;
        Ok(Prepared {
            zone_names: model.zones.iter().map(|z| z.name.clone()).collect(),
            zone_plans: model
                .zones
                .iter()
                .map(|z| ZonePlan {
                    name: z.name.clone(),
                    x: [z.x_min, z.x_max],
                    y: [z.y_min, z.y_max],
                    z: [z.z_min, z.z_max],
                })
                .collect(),
            a_d: a_d.data.try_into().map_err(|_| shape_error())?,
            b_d: b_d.data.try_into().map_err(|_| shape_error())?,
            out_temp: data.temp_air.clone(),
            ghi: data.ghi.iter().map(|g| g / tz_scale / ghi_max).collect(),
            ground_monthly: data.ground_temp_monthly,
            carbon_hourly: data.carbon_hourly,
            price_hourly: data.price_hourly,
        })
    }

    fn shared() -> Result<Arc<Prepared>, EnvError> {
        static SHARED: OnceLock<Result<Arc<Prepared>, EnvError>> = OnceLock::new();
        SHARED
            .get_or_init(|| Prepared::build().map(Arc::new))
            .clone()
    }

    fn hours(&self) -> usize {
        self.out_temp.len()
    }

    /// Ground temperature at hour `h`. Quirk kept: the reference tiles the
    /// 12 *monthly* values per time step, so they repeat every 12 hours.
    fn ground(&self, h: usize) -> f64 {
        self.ground_monthly[h % 12]
    }
}

fn shape_error() -> EnvError {
    EnvError::Other(format!("{ENV_ID}: model matrices have the wrong shape"))
}

/// Settings from [`EnvOptions`].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Settings {
    start_hour: Option<usize>,
    weather_noise: bool,
    initial_temp: f64,
    /// Clip actions to [−1, 1] (ours) or pass finite ones through (the reference).
    clip_actions: bool,
}

/// The Building-9d environment. Create with [`Building9d::new`] or [`make`].
pub struct Building9d {
    spec: EnvSpec,
    model: Arc<Prepared>,
    settings: Settings,
    rng: ChaCha8Rng,
    noise: Normal<f64>,
    /// Zone temperatures of the state, *after* clipping to [0, 40] °C: the
    /// reference feeds these back into the dynamics.
    temps: [f64; N_ZONES],
    start: usize,
    t: usize,
    active: bool,
    /// Carbon and price signals of this episode (noisy if enabled), indexed
    /// by step: entry k belongs to hour `start + k`.
    carbon: Vec<f64>,
    price: Vec<f64>,
    history: RampHistory,
}

/// Builds the environment behind the registry's `building-9d` id.
pub fn make(options: EnvOptions) -> Result<Box<dyn MoEnv>, EnvError> {
    Ok(Box::new(Building9d::new(options)?))
}

impl Building9d {
    /// Option keys this environment accepts.
    pub const OPTION_KEYS: [&'static str; 4] = [
        "start_hour",
        "weather_noise",
        "initial_temp",
        "clip_actions",
    ];

    /// Creates the environment; see the module docs for the options.
    pub fn new(mut options: EnvOptions) -> Result<Self, EnvError> {
        let model = Prepared::shared()?;
        let max_start = model.hours() - EPISODE_STEPS;
        let start_hour = match options.take(ENV_ID, "start_hour", |v| Some(v.to_string()))? {
            None => None,
            Some(text) => match text.parse::<usize>() {
                Ok(h) if h <= max_start => Some(h),
                _ => {
                    return Err(EnvError::BadOption {
                        env: ENV_ID.to_string(),
                        message: format!(
                            "start_hour={text}: expected a whole hour in 0..={max_start} \
                             (the embedded weather has {} hours and an episode needs \
                             {EPISODE_STEPS})",
                            model.hours()
                        ),
                    });
                }
            },
        };
        let weather_noise = options.take_bool(ENV_ID, "weather_noise", true)?;
        let initial_temp = options.take_f64(ENV_ID, "initial_temp", TARGET_TEMP)?;
        let clip_actions = options.take_bool(ENV_ID, "clip_actions", true)?;
        options.finish(ENV_ID, &Self::OPTION_KEYS)?;
        let noise = Normal::new(0.0, SIGNAL_NOISE_STD)
            .map_err(|e| EnvError::Other(format!("{ENV_ID}: {e}")))?;
        Ok(Building9d {
            spec: EnvSpec {
                clips_actions: clip_actions,
                ..spec()
            },
            model,
            settings: Settings {
                start_hour,
                weather_noise,
                initial_temp,
                clip_actions,
            },
            rng: seeding::unseeded(),
            noise,
            temps: [0.0; N_ZONES],
            start: 0,
            t: 0,
            active: false,
            carbon: vec![0.0; EPISODE_STEPS],
            price: vec![0.0; EPISODE_STEPS],
            history: RampHistory::default(),
        })
    }

    /// Zone names in state order (sorted by centroid height).
    pub fn zone_names(&self) -> &[String] {
        &self.model.zone_names
    }

    /// Unscaled bounds of every observation entry (°C for temperatures): the
    /// observation is `(x − low) / (high − low)` of the clipped value.
    pub fn unscaled_obs_bounds() -> (Vec<f64>, Vec<f64>) {
        let mut low = vec![ZONE_TEMP_LOW; N_ZONES];
        let mut high = vec![ZONE_TEMP_HIGH; N_ZONES];
        low.extend(STATE_LOW);
        high.extend(STATE_HIGH);
        (low, high)
    }

    /// Zone boxes in state order (for drawing a floor plan, e.g. the live demo).
    pub fn zone_plans(&self) -> &[ZonePlan] {
        &self.model.zone_plans
    }

    /// The zero-order-hold matrices, row-major: `A_d` (23×23) and `B_d`
    /// (23×27, input order occupancy, ground, outdoor, 23 HVAC, solar).
    pub fn discrete_matrices(&self) -> (&[f64], &[f64]) {
        (&self.model.a_d, &self.model.b_d)
    }

    /// Start hour (index into the weather year) of the current episode.
    pub fn start_hour(&self) -> usize {
        self.start
    }

    fn check_buffer(&self, what: &str, got: usize, expected: usize) -> Result<(), EnvError> {
        if got == expected {
            Ok(())
        } else {
            Err(EnvError::Other(format!(
                "{ENV_ID}: {what} has {got} entries, expected {expected}"
            )))
        }
    }

    /// Validates an action and writes it into `out`, clipped to [−1, 1] if `clip`.
    fn checked_action(
        action: Action<'_>,
        clip: bool,
        out: &mut [f64; N_ZONES],
    ) -> Result<(), EnvError> {
        let bad = |message: String| EnvError::BadAction {
            env: ENV_ID.to_string(),
            message,
        };
        let Action::Continuous(values) = action else {
            return Err(bad(format!(
                "expected a continuous action of length {N_ZONES}, got a discrete index"
            )));
        };
        if values.len() != N_ZONES {
            return Err(bad(format!(
                "action has length {}, expected {N_ZONES}",
                values.len()
            )));
        }
        for (k, (&v, o)) in values.iter().zip(out.iter_mut()).enumerate() {
            if v.is_nan() {
                return Err(bad(format!("action component {k} is NaN")));
            }
            if !clip && v.is_infinite() {
                return Err(bad(format!(
                    "action component {k} is {v}: with clip_actions=false every \
                     component must be finite"
                )));
            }
            *o = if clip { v.clamp(-1.0, 1.0) } else { v };
        }
        Ok(())
    }

    /// Writes the observation for hour `start + step` with occupant power
    /// `occupant_w`; the zone part comes from `self.temps`.
    fn observe(&self, step: usize, occupant_w: f64, obs: &mut [f64]) {
        let h = self.start + step;
        let m = &self.model;
        for (o, &t) in obs.iter_mut().zip(&self.temps) {
            *o = (t - ZONE_TEMP_LOW) / (ZONE_TEMP_HIGH - ZONE_TEMP_LOW);
        }
        let exogenous = [
            m.out_temp[h],
            m.ghi[h],
            m.ground(h),
            occupant_w / 1000.0,
            self.carbon[step],
            self.price[step],
        ];
        for (k, v) in exogenous.into_iter().enumerate() {
            let (lo, hi) = (STATE_LOW[k], STATE_HIGH[k]);
            obs[N_ZONES + k] = (v.clamp(lo, hi) - lo) / (hi - lo);
        }
    }
}

/// The environment's spec (with the default `clip_actions=true`).
pub fn spec() -> EnvSpec {
    EnvSpec {
        id: ENV_ID.to_string(),
        obs_space: BoxSpace::uniform(OBS_DIM, 0.0, 1.0),
        action_space: ActionSpace::Box(BoxSpace::uniform(N_ZONES, -1.0, 1.0)),
        objectives: OBJECTIVE_NAMES.iter().map(|s| s.to_string()).collect(),
        ref_point: vec![0.0; N_OBJECTIVES],
        gamma: 1.0,
        max_episode_steps: Some(EPISODE_STEPS),
        clips_actions: true,
    }
}

impl MoEnv for Building9d {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.check_buffer("observation buffer", obs.len(), OBS_DIM)?;
        seeding::reseed(&mut self.rng, seed);
        self.start = match self.settings.start_hour {
            Some(h) => h,
            None => self.rng.random_range(START_HOURS),
        };
        for k in 0..EPISODE_STEPS {
            let h = self.start + k;
            self.carbon[k] = self.model.carbon_hourly[h % 24];
            self.price[k] = self.model.price_hourly[h % 24];
        }
        if self.settings.weather_noise {
            // The reference draws every carbon value, then every price value.
            for c in self.carbon.iter_mut() {
                *c += self.noise.sample(&mut self.rng);
            }
            for p in self.price.iter_mut() {
                *p += self.noise.sample(&mut self.rng);
            }
        }
        let t0 = self.settings.initial_temp;
        // Occupant power uses the unclipped initial temperature, the state
        // keeps the clipped one (reference order).
        let occupant_w = occupant_power([t0; N_ZONES].iter().sum::<f64>() / N_ZONES as f64);
        self.temps = [t0.clamp(ZONE_TEMP_LOW, ZONE_TEMP_HIGH); N_ZONES];
        self.t = 0;
        self.history = RampHistory::default();
        self.active = true;
        self.observe(0, occupant_w, obs);
        // The reference returns reset's observation as float32 (steps' as float64).
        for o in obs.iter_mut() {
            *o = *o as f32 as f64;
        }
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
                env: ENV_ID.to_string(),
            });
        }
        self.check_buffer("observation buffer", obs.len(), OBS_DIM)?;
        self.check_buffer("reward buffer", reward.len(), N_OBJECTIVES)?;
        let mut a = [0.0; N_ZONES];
        Self::checked_action(action, self.settings.clip_actions, &mut a)?;

        // Step t uses the weather of hour start + t, the same hour that
        // reset (t = 0) or the previous step showed.
        let h = self.start + self.t;
        let m = &self.model;
        let mean_temp = self.temps.iter().sum::<f64>() / N_ZONES as f64;
        let occupant_w = occupant_power(mean_temp);
        let mut u = [0.0; N_INPUTS];
        u[INPUT_OCCUPANCY] = occupant_w;
        u[INPUT_GROUND] = m.ground(h);
        u[INPUT_OUTDOOR] = m.out_temp[h];
        u[INPUT_HVAC..INPUT_HVAC + N_ZONES].copy_from_slice(&a);
        u[SOLAR_INPUT] = m.ghi[h];

        let mut new_temps = [0.0; N_ZONES];
        for (i, t_new) in new_temps.iter_mut().enumerate() {
            let a_row = &m.a_d[i * N_ZONES..(i + 1) * N_ZONES];
            let b_row = &m.b_d[i * N_INPUTS..(i + 1) * N_INPUTS];
            let ax: f64 = a_row.iter().zip(&self.temps).map(|(p, q)| p * q).sum();
            let bu: f64 = b_row.iter().zip(&u).map(|(p, q)| p * q).sum();
            *t_new = ax + bu;
        }

        // Comfort sees the unclipped temperatures; the state keeps clipped ones.
        objectives::rewards(&new_temps, TARGET_TEMP, &a, &self.history, reward);
        self.history.push(&a);
        for (s, t) in self.temps.iter_mut().zip(new_temps) {
            *s = t.clamp(ZONE_TEMP_LOW, ZONE_TEMP_HIGH);
        }
        self.observe(self.t, occupant_w, obs);
        self.t += 1;
        let done = self.t >= EPISODE_STEPS;
        if done {
            self.active = false;
        }
        // The reference returns (done, done): terminated and truncated together.
        Ok(StepInfo {
            terminated: done,
            truncated: done,
        })
    }
}

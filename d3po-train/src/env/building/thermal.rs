//! The linear RC thermal model of the building and its zero-order-hold
//! discretisation, assembled by the rules of C-MORL's `ParameterGenerator`
//! / `Nfind_neighbor` and `BuildingEnv_9d.__init__` (themselves from
//! SustainGym's BEAR). Floating-point operations follow the reference's
//! order where it is cheap to do so, so the matrices agree to ~1e-15.
//!
//! Continuous model, written as `dT/dt = A T + B u` with
//! `u = [occupancy power, T_ground, T_out, a_0..a_{n−1}, ghi]`:
//!
//! ```text
//! C_i dT_i/dt = Σ_j K_ij (T_j − T_i) + K_i,out (T_out − T_i)
//!             + K_i,ground (T_ground − T_i) + P_max a_i + w_i·SHGC·ghi
//! ```

use std::cmp::Ordering;

use super::data::{BuildingData, Zone};
use super::linalg::{Matrix, expm, solve};

/// kg/m³ (the reference's `Air`).
const AIR_DENSITY: f64 = 1.225;
/// J/(kg·K) (the reference's `SpecificHeat_avg`).
const SPECIFIC_HEAT: f64 = 1000.0;
/// Window solar heat gain coefficient (`shgc` default).
const SHGC: f64 = 0.252;
/// Extra loss factor on solar gain (`shgc_weight` default).
const SHGC_WEIGHT: f64 = 0.01;
/// Extra loss factor on ground contact (`ground_weight` default).
const GROUND_WEIGHT: f64 = 0.5;
/// Power of one HVAC unit at |a| = 1, W (`max_power` default).
pub(crate) const MAX_POWER: f64 = 8000.0;
/// Step length, s (`time_reso` default: hourly).
pub(crate) const TIME_STEP: f64 = 3600.0;

/// Input columns of `B` (and entries of the input vector `u`).
pub(crate) const INPUT_OCCUPANCY: usize = 0;
pub(crate) const INPUT_GROUND: usize = 1;
pub(crate) const INPUT_OUTDOOR: usize = 2;
/// First HVAC column; zone `i` is driven by column `INPUT_HVAC + i`.
pub(crate) const INPUT_HVAC: usize = 3;

/// The continuous model.
#[derive(Clone, Debug)]
pub(crate) struct RcModel {
    /// Zones sorted by centroid height (stable): the state order.
    pub zones: Vec<Zone>,
    /// Heat capacity of each zone, J/K (only the tests read it back).
    #[cfg_attr(not(test), expect(dead_code, reason = "checked by the unit tests"))]
    pub capacity: Vec<f64>,
    /// `n × n` state matrix, 1/s.
    pub a: Matrix,
    /// `n × (n + 4)` input matrix.
    pub b: Matrix,
}

impl RcModel {
    /// Number of zones.
    pub fn n(&self) -> usize {
        self.zones.len()
    }
}

/// A rectangle in plan: `[x, y]` corners as the reference passes them.
type Corner = [f64; 2];

fn plan(z: &Zone) -> (Corner, Corner) {
    ([z.x_min, z.y_min], [z.x_max, z.y_max])
}

/// Same-layer adjacency test (`checkconnect`): a corner of room 1 lies in
/// room 2, bounds inclusive.
fn touches_in_layer(r1: (Corner, Corner), r2: (Corner, Corner)) -> bool {
    let inside =
        |p: Corner| p[0] >= r2.0[0] && p[0] <= r2.1[0] && p[1] >= r2.0[1] && p[1] <= r2.1[1];
    inside(r1.0) || inside(r1.1)
}

/// Between-layer overlap test (`checkconnect_layer`): half-open bounds, so
/// plans that only share an edge do not count.
fn overlaps_between_layers(r1: (Corner, Corner), r2: (Corner, Corner)) -> bool {
    let (min1, max1) = r1;
    let (min2, max2) = r2;
    (min1[0] >= min2[0] && min1[0] < max2[0] && min1[1] >= min2[1] && min1[1] < max2[1])
        || (max1[0] > min2[0] && max1[0] <= max2[0] && max1[1] > min2[1] && max1[1] <= max2[1])
}

/// Extent of the intersection of two plans along axis `k` (may be ≤ 0).
fn overlap(r1: (Corner, Corner), r2: (Corner, Corner), k: usize) -> f64 {
    r1.1[k].min(r2.1[k]) - r1.0[k].max(r2.0[k])
}

/// Sorts the zones by centroid height (stable, like Python's `list.sort`)
/// and groups equal heights into layers, returning index ranges.
fn layers(zones: &mut [Zone]) -> Vec<std::ops::Range<usize>> {
    zones.sort_by(|a, b| {
        a.centroid_z
            .partial_cmp(&b.centroid_z)
            .unwrap_or(Ordering::Equal)
    });
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=zones.len() {
        if i == zones.len() || zones[i].centroid_z != zones[start].centroid_z {
            out.push(start..i);
            start = i;
        }
    }
    out
}

/// Assembles the continuous RC model from the zone table.
pub(crate) fn rc_model(data: &BuildingData) -> RcModel {
    let mut zones = data.zones.clone();
    let layers = layers(&mut zones);
    let n = zones.len();
    let u = data.u_values;
    // Conductances (W/K): columns 0..n between zones, column n to outdoors.
    let mut k = Matrix::zeros(n, n + 1);
    let mut capacity = vec![0.0; n];
    let mut window = vec![0.0; n];

    for (li, layer) in layers.iter().enumerate() {
        // Floors/ceilings: only between consecutive layers.
        if let Some(next) = layers.get(li + 1) {
            for i in layer.clone() {
                for j in next.clone() {
                    let (r1, r2) = (plan(&zones[i]), plan(&zones[j]));
                    if overlaps_between_layers(r2, r1) || overlaps_between_layers(r1, r2) {
                        let area = overlap(r1, r2, 1) * overlap(r1, r2, 0);
                        let g = area * (u.floor * u.ceiling / (u.floor + u.ceiling));
                        k.set(j, i, g);
                        k.set(i, j, g);
                    }
                }
            }
        }
        let last = layer.end - 1;
        for i in layer.clone() {
            let z = &zones[i];
            let height = z.z_max - z.z_min;
            let (xl, yl) = (z.x_max - z.x_min, z.y_max - z.y_min);
            capacity[i] = SPECIFIC_HEAT * height * xl * yl * AIR_DENSITY;
            window[i] = z.exterior_window_area;
            // Quirk kept: the roof term goes to the *last zone of every layer*
            // (basement and plenums included), not only to the top floor.
            if i == last {
                k.set(
                    i,
                    n,
                    z.exterior_net_wall_area * u.outwall
                        + xl * yl * u.roof
                        + z.exterior_window_area * u.window,
                );
            } else if z.exterior_net_wall_area > 0.0 {
                k.set(
                    i,
                    n,
                    z.exterior_net_wall_area * u.outwall + z.exterior_window_area * u.window,
                );
            }
            // Walls within the layer. Quirk kept: the "wall length" is the
            // diagonal of the plans' overlap box, not the shared edge.
            for (j, other) in zones.iter().enumerate().take(layer.end).skip(i + 1) {
                let (r1, r2) = (plan(z), plan(other));
                if touches_in_layer(r2, r1) || touches_in_layer(r1, r2) {
                    let dy = overlap(r1, r2, 1);
                    let dx = overlap(r1, r2, 0);
                    let length = (dy * dy + dx * dx).sqrt();
                    let g = height * length * u.intwall;
                    k.set(j, i, g);
                    k.set(i, j, g);
                }
            }
        }
    }

    // Ground contact: the first layer only, through its floor area.
    let mut ground = vec![0.0; n];
    for i in layers.first().cloned().unwrap_or(0..0) {
        ground[i] = zones[i].floor_area * u.groundfloor * GROUND_WEIGHT;
    }

    // The reference scales the solar gain by max(GHI)/(|TZ|/60) (units as
    // written there) and feeds ghi normalised by the same maximum.
    let tz_scale = data.timezone_hours.abs() / 60.0;
    let shgc = SHGC * SHGC_WEIGHT * (data.ghi_year_max / tz_scale);

    let mut a = Matrix::zeros(n, n);
    let mut b = Matrix::zeros(n, n + 4);
    for i in 0..n {
        let c = capacity[i];
        let mut loss = 0.0;
        for j in 0..=n {
            loss += -(k.get(i, j) / c);
        }
        for j in 0..n {
            a.set(i, j, k.get(i, j) / c);
        }
        let ground_rate = ground[i] / c;
        a.set(i, i, loss - ground_rate);
        // Occupancy column stays zero: the reference's `full_occ` is 0, so
        // occupant heat never reaches the dynamics (only the observation).
        b.set(i, INPUT_GROUND, ground_rate);
        b.set(i, INPUT_OUTDOOR, k.get(i, n) / c);
        b.set(i, INPUT_HVAC + i, MAX_POWER / c);
        b.set(i, INPUT_HVAC + n, window[i] * shgc / c);
    }
    RcModel {
        zones,
        capacity,
        a,
        b,
    }
}

/// Zero-order hold over `dt` seconds: `A_d = e^{A dt}`,
/// `B_d = A⁻¹ (A_d − I) B`. `None` if `A` is singular (no heat path to the
/// outside or ground) or the exponential fails.
pub(crate) fn discretise(model: &RcModel, dt: f64) -> Option<(Matrix, Matrix)> {
    let n = model.n();
    let a_d = expm(&model.a.scaled(dt))?;
    let a_d_minus_i = Matrix::combination(&[(1.0, &a_d), (-1.0, &Matrix::identity(n))]);
    let m = solve(&model.a, &a_d_minus_i)?;
    let b_d = m.mul(&model.b);
    Some((a_d, b_d))
}

#[cfg(test)]
mod tests {
    use super::super::data::embedded;
    use super::*;

    fn model() -> RcModel {
        rc_model(&embedded().unwrap())
    }

    fn index(m: &RcModel, name: &str) -> usize {
        m.zones.iter().position(|z| z.name == name).unwrap()
    }

    #[test]
    fn zones_sort_into_the_reference_layers_and_floor_split() {
        let mut zones = embedded().unwrap().zones;
        let sizes: Vec<usize> = layers(&mut zones).iter().map(|r| r.len()).collect();
        assert_eq!(sizes, [2, 6, 1, 6, 1, 6, 1]);
        // Floor split 0..9 / 9..16 / 16..23: basements + ground floor + its
        // plenum, then mid floor + plenum, then top floor + plenum.
        assert_eq!(zones[0].name, "BASEMENT");
        assert_eq!(zones[1].name, "DATACENTER_BASEMENT_ZN_6");
        assert_eq!(zones[8].name, "GROUNDFLOOR_PLENUM");
        assert_eq!(zones[9].name, "CORE_MID");
        assert_eq!(zones[15].name, "MIDFLOOR_PLENUM");
        assert_eq!(zones[22].name, "TOPFLOOR_PLENUM");
    }

    #[test]
    fn uniform_temperature_is_an_equilibrium() {
        // If indoors, outdoors and ground share one temperature and nothing
        // is heated, nothing changes: each row of A plus the ground and
        // outdoor input columns sums to zero (conservation of heat).
        let m = model();
        for i in 0..m.n() {
            let row: f64 = (0..m.n()).map(|j| m.a.get(i, j)).sum::<f64>()
                + m.b.get(i, INPUT_GROUND)
                + m.b.get(i, INPUT_OUTDOOR);
            assert!(row.abs() < 1e-13 * m.a.get(i, i).abs(), "row {i}: {row}");
        }
    }

    #[test]
    fn conductances_are_reciprocal() {
        // C_i A_ij = C_j A_ji = K_ij.
        let m = model();
        for i in 0..m.n() {
            for j in 0..m.n() {
                if i != j {
                    let kij = m.capacity[i] * m.a.get(i, j);
                    let kji = m.capacity[j] * m.a.get(j, i);
                    assert!((kij - kji).abs() <= 1e-9 * kij.abs().max(1.0), "{i},{j}");
                }
            }
        }
    }

    #[test]
    fn hand_computed_entries_match() {
        let m = model();
        let basement = index(&m, "BASEMENT");
        let dc_basement = index(&m, "DATACENTER_BASEMENT_ZN_6");
        // BASEMENT: x 16.08..73.11, y 0..48.74, z -2.44..0, floor 2779.43 m².
        let c = 1000.0 * 2.44 * (73.11 - 16.08) * 48.74 * 1.225;
        assert!((m.capacity[basement] - c).abs() < 1e-6);
        let ground = 2779.43 * 3.839 * 0.5 / c;
        assert!((m.b.get(basement, INPUT_GROUND) - ground).abs() < 1e-18);
        assert!((m.b.get(basement, INPUT_HVAC + basement) - 8000.0 / c).abs() < 1e-18);
        // The roof quirk: the underground data-centre zone, last of the
        // basement layer, loses heat to outdoors through a "roof".
        let c_dc = 1000.0 * 2.44 * 16.08 * 48.74 * 1.225;
        let roof = 16.08 * 48.74 * 0.228 / c_dc;
        assert!((m.b.get(dc_basement, INPUT_OUTDOOR) - roof).abs() < 1e-18);
        assert_eq!(m.b.get(basement, INPUT_OUTDOOR), 0.0);
        // Occupancy never drives the dynamics.
        assert!((0..m.n()).all(|i| m.b.get(i, INPUT_OCCUPANCY) == 0.0));
    }

    #[test]
    fn discretisation_matches_fine_rk4_integration() {
        // Integrate dT/dt = A T + B u over one hour with RK4 at 0.36 s steps
        // from a non-uniform state under a fixed input, and compare with
        // A_d T + B_d u. Independent of expm and of the linear solve.
        let m = model();
        let n = m.n();
        let (a_d, b_d) = discretise(&m, TIME_STEP).unwrap();
        let x0: Vec<f64> = (0..n)
            .map(|i| 12.0 + (i as f64 * 0.7).sin() * 6.0)
            .collect();
        let mut u = vec![0.0; n + 4];
        u[INPUT_GROUND] = 18.3;
        u[INPUT_OUTDOOR] = 9.0;
        for i in 0..n {
            u[INPUT_HVAC + i] = ((i as f64) * 0.37).cos() * 0.8;
        }
        u[INPUT_HVAC + n] = 0.34;
        let deriv = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    (0..n).map(|j| m.a.get(i, j) * x[j]).sum::<f64>()
                        + (0..n + 4).map(|j| m.b.get(i, j) * u[j]).sum::<f64>()
                })
                .collect()
        };
        let steps = 10_000;
        let h = TIME_STEP / steps as f64;
        let mut x = x0.clone();
        for _ in 0..steps {
            let k1 = deriv(&x);
            let x2: Vec<f64> = x.iter().zip(&k1).map(|(a, k)| a + 0.5 * h * k).collect();
            let k2 = deriv(&x2);
            let x3: Vec<f64> = x.iter().zip(&k2).map(|(a, k)| a + 0.5 * h * k).collect();
            let k3 = deriv(&x3);
            let x4: Vec<f64> = x.iter().zip(&k3).map(|(a, k)| a + h * k).collect();
            let k4 = deriv(&x4);
            for i in 0..n {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        for (i, rk4) in x.iter().enumerate() {
            let zoh = (0..n).map(|j| a_d.get(i, j) * x0[j]).sum::<f64>()
                + (0..n + 4).map(|j| b_d.get(i, j) * u[j]).sum::<f64>();
            assert!((zoh - rk4).abs() < 1e-7, "zone {i}: zoh {zoh} rk4 {rk4}");
        }
    }
}

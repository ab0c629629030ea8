//! Unit tests of the Building-9d env that need its internals (the
//! continuous model); the fidelity test against the reference trajectory
//! lives in `d3po-train/tests/building9d.rs`.

use super::linalg::{Matrix, solve};
use super::*;

fn env(opts: &[&str]) -> Building9d {
    Building9d::new(EnvOptions::parse(opts).unwrap()).unwrap()
}

fn a_d_matrix(e: &Building9d) -> Matrix {
    Matrix {
        rows: N_ZONES,
        cols: N_ZONES,
        data: e.discrete_matrices().0.to_vec(),
    }
}

#[test]
fn discrete_matrices_are_finite_and_stable() {
    let e = env(&[]);
    let (a_d, b_d) = e.discrete_matrices();
    assert!(a_d.iter().chain(b_d).all(|v| v.is_finite()));
    let a = a_d_matrix(&e);
    // Spectral radius by power iteration on A_d: the RC matrix is similar to
    // a symmetric negative-definite one, so the dominant eigenvalue of A_d
    // is real, positive and simple.
    let mut v = vec![1.0; N_ZONES];
    let mut lambda = 0.0;
    for _ in 0..2000 {
        let w: Vec<f64> = (0..N_ZONES)
            .map(|i| (0..N_ZONES).map(|j| a.get(i, j) * v[j]).sum())
            .collect();
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        lambda = norm / v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v = w.iter().map(|x| x / norm).collect();
    }
    assert!(
        lambda > 0.1 && lambda < 0.99,
        "spectral radius estimate {lambda}"
    );
    // And ‖A_d^k‖ decays geometrically at about that rate.
    let mut p = a.clone();
    for _ in 0..6 {
        p = p.mul(&p); // A_d^64 after six squarings
    }
    let frob = p.data.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(frob < 1e-6, "‖A_d^64‖_F = {frob}");
    assert!(frob < 10.0 * (N_ZONES as f64) * lambda.powi(64));
}

#[test]
fn constant_inputs_converge_to_the_continuous_fixed_point() {
    // With u held constant, x* = −A⁻¹ B u solves A x + B u = 0 and must
    // also be the fixed point of x ← A_d x + B_d u.
    let data = data::embedded().unwrap();
    let model = thermal::rc_model(&data);
    let mut u = Matrix::zeros(N_INPUTS, 1);
    u.set(INPUT_GROUND, 0, 15.0);
    u.set(INPUT_OUTDOOR, 0, 5.0);
    for i in 0..N_ZONES {
        u.set(INPUT_HVAC + i, 0, if i % 3 == 0 { 0.4 } else { -0.1 });
    }
    u.set(SOLAR_INPUT, 0, 0.5);
    let rhs = model.b.mul(&u).scaled(-1.0);
    let fixed = solve(&model.a, &rhs).unwrap();
    let e = env(&[]);
    let (a_d, b_d) = e.discrete_matrices();
    let mut x = [20.0; N_ZONES];
    for _ in 0..400 {
        let mut next = [0.0; N_ZONES];
        for (i, n) in next.iter_mut().enumerate() {
            *n = (0..N_ZONES)
                .map(|j| a_d[i * N_ZONES + j] * x[j])
                .sum::<f64>()
                + (0..N_INPUTS)
                    .map(|j| b_d[i * N_INPUTS + j] * u.get(j, 0))
                    .sum::<f64>();
        }
        x = next;
    }
    for (i, got) in x.iter().enumerate() {
        let want = fixed.get(i, 0);
        assert!(
            (got - want).abs() < 1e-9 * want.abs().max(1.0),
            "zone {i}: {got} vs {want}"
        );
    }
}

#[test]
fn zero_action_trajectory_matches_independent_ode_integration() {
    // 48 hours of zero action from a fixed start, compared with an explicit
    // Euler integration of the continuous ODE at 0.9 s steps (4000 per hour)
    // with the weather of each hour held (zero-order hold), built directly
    // from the raw embedded weather. Zero action keeps every zone inside
    // [0, 40] °C here, so the observation clipping does not act.
    let start = 37;
    let mut e = env(&["start_hour=37", "weather_noise=false"]);
    let data = data::embedded().unwrap();
    let model = thermal::rc_model(&data);
    let mut obs = [0.0; OBS_DIM];
    let mut reward = [0.0; N_OBJECTIVES];
    e.reset(Some(0), &mut obs).unwrap();
    let mut x = [20.0; N_ZONES];
    let zero = [0.0; N_ZONES];
    let sub = 4000;
    let dt = TIME_STEP / sub as f64;
    for t in 0..48 {
        let h = start + t;
        let mut u = [0.0; N_INPUTS];
        u[INPUT_GROUND] = data.ground_temp_monthly[h % 12];
        u[INPUT_OUTDOOR] = data.temp_air[h];
        u[SOLAR_INPUT] = data.ghi[h] / data.ghi_year_max;
        for _ in 0..sub {
            let mut dx = [0.0; N_ZONES];
            for (i, d) in dx.iter_mut().enumerate() {
                *d = (0..N_ZONES).map(|j| model.a.get(i, j) * x[j]).sum::<f64>()
                    + (0..N_INPUTS).map(|j| model.b.get(i, j) * u[j]).sum::<f64>();
            }
            for i in 0..N_ZONES {
                x[i] += dt * dx[i];
            }
        }
        e.step(Action::Continuous(&zero), &mut obs, &mut reward)
            .unwrap();
        for i in 0..N_ZONES {
            assert!(
                (0.0..40.0).contains(&x[i]),
                "hour {t} zone {i} left [0, 40]: {}",
                x[i]
            );
            // Euler's global error at this step size is ~1e-4 °C for the
            // fastest (small data-centre) zones.
            assert!(
                (obs[i] * 40.0 - x[i]).abs() < 2e-3,
                "hour {t} zone {i}: env {} ode {}",
                obs[i] * 40.0,
                x[i]
            );
        }
        // The observation shows the weather the step used.
        assert_eq!(obs[N_ZONES], (data.temp_air[h] + 40.0) / 80.0);
        assert_eq!(
            obs[N_ZONES + 2],
            (data.ground_temp_monthly[h % 12] + 40.0) / 80.0
        );
        assert_eq!(obs[N_ZONES + 4], data.carbon_hourly[h % 24]);
        assert_eq!(obs[N_ZONES + 5], data.price_hourly[h % 24]);
        // Zero action: full energy reward, and ramp 0 then n_k.
        assert_eq!(&reward[3..6], &[9.0, 7.0, 7.0]);
        let ramp: [f64; 3] = if t < 2 { [0.0; 3] } else { [9.0, 7.0, 7.0] };
        assert_eq!(&reward[6..], &ramp);
        let comfort0 = (180.0 - x[..9].iter().map(|v| (v - 20.0).abs()).sum::<f64>()) / 20.0;
        assert!((reward[0] - comfort0).abs() < 2e-3);
    }
}

#[test]
fn clipped_temperatures_feed_back_and_comfort_sees_unclipped() {
    // Full cooling drives zones below 0 °C within a few hours. The
    // observation shows 0, the next update starts from the clipped 0 (not
    // from the true value), and comfort counts the true temperature.
    let start = 10;
    let mut e = env(&["start_hour=10", "weather_noise=false"]);
    let mut obs = [0.0; OBS_DIM];
    let mut reward = [0.0; N_OBJECTIVES];
    e.reset(Some(1), &mut obs).unwrap();
    let cold = [-1.0; N_ZONES];
    let update = |e: &Building9d, x: &[f64; N_ZONES], h: usize| -> [f64; N_ZONES] {
        let (a_d, b_d) = e.discrete_matrices();
        let m = &e.model;
        let mut u = [0.0; N_INPUTS];
        u[INPUT_GROUND] = m.ground(h);
        u[INPUT_OUTDOOR] = m.out_temp[h];
        u[INPUT_HVAC..INPUT_HVAC + N_ZONES].copy_from_slice(&cold);
        u[SOLAR_INPUT] = m.ghi[h];
        let mut out = [0.0; N_ZONES];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0..N_ZONES)
                .map(|j| a_d[i * N_ZONES + j] * x[j])
                .sum::<f64>()
                + (0..N_INPUTS)
                    .map(|j| b_d[i * N_INPUTS + j] * u[j])
                    .sum::<f64>();
        }
        out
    };
    let mut unclipped = [20.0; N_ZONES];
    let mut saw_negative = false;
    let mut saw_feedback = false;
    for t in 0..12 {
        let from_state = update(&e, &e.temps, start + t);
        let from_truth = update(&e, &unclipped, start + t);
        e.step(Action::Continuous(&cold), &mut obs, &mut reward)
            .unwrap();
        for i in 0..N_ZONES {
            assert!((obs[i] - from_state[i].clamp(0.0, 40.0) / 40.0).abs() < 1e-12);
        }
        let err0: f64 = from_state[..9].iter().map(|t| (t - 20.0).abs()).sum();
        assert!((reward[0] - (180.0 - err0) / 20.0).abs() < 1e-5, "hour {t}");
        if from_state.iter().any(|&x| x < 0.0) {
            saw_negative = true;
        }
        if from_state
            .iter()
            .zip(&from_truth)
            .any(|(a, b)| (a - b).abs() > 0.1)
        {
            saw_feedback = true;
        }
        unclipped = from_truth;
        assert!(e.temps.iter().all(|&x| (0.0..=40.0).contains(&x)));
    }
    assert!(
        saw_negative,
        "full cooling should push some zone below 0 °C"
    );
    assert!(saw_feedback, "clipping should change later temperatures");
}

#[test]
fn occupant_power_reaches_only_the_observation() {
    // −56.2 W at 20 °C by the polynomial; scaled (p/1000 + 1)/2.
    let p = occupant_power(20.0);
    assert!((p + 56.2).abs() < 0.1, "{p}");
    let mut e = env(&["start_hour=5", "weather_noise=false"]);
    let mut obs = [0.0; OBS_DIM];
    e.reset(Some(3), &mut obs).unwrap();
    assert_eq!(obs[N_ZONES + 3], ((p / 1000.0 + 1.0) / 2.0) as f32 as f64);
    let (_, b_d) = e.discrete_matrices();
    assert!((0..N_ZONES).all(|i| b_d[i * N_INPUTS + INPUT_OCCUPANCY] == 0.0));
}

//! The native environments against the real MO-Gymnasium 1.3.2: every
//! trajectory recorded in `envs_reference/` is replayed step by step
//! (observation, reward, `terminated`, `truncated`), the spaces and
//! registered limits are compared, and the known Pareto fronts are compared
//! with the reference's `pareto_front(gamma)`.
//!
//! Tolerances. The reference hands out float32 observations and rewards and
//! our envs round to float32 the same way, so every compared value is a
//! float32. The grid worlds compute with small integers and table values:
//! they must agree exactly. Mountain car and minecart integrate in f64 with
//! `cos`/`sin`/`sqrt`; a last-bit difference between two libm's `cos` could
//! move a value across a float32 rounding boundary, so they may differ by
//! one float32 ulp (≈ 6e-8 relative). Fronts are f64 sums of powers of γ,
//! where `powi` (repeated products) and Python's `**` (`pow`) may differ in
//! the last bits: relative 1e-12.

mod envs_reference;

use d3po_train::env::deep_sea_treasure::{self, DstMap};
use d3po_train::env::minecart::Minecart;
use d3po_train::env::{
    Action, ActionSpace, EnvError, EnvOptions, MoEnv, fruit_tree, make, resource_gathering,
};
use envs_reference as reference;

fn options(pairs: &[(&str, &str)]) -> EnvOptions {
    pairs
        .iter()
        .fold(EnvOptions::new(), |o, (k, v)| o.with(k, v))
}

/// Distance in float32 ulps between two values that are float32 numbers.
fn f32_ulps(a: f64, b: f64) -> u32 {
    // Maps the float32 bit patterns onto a monotone integer line.
    let key = |x: f64| {
        let bits = (x as f32).to_bits() as i64;
        if bits < 0x8000_0000 {
            bits
        } else {
            0x8000_0000 - bits
        }
    };
    assert_eq!(a as f32 as f64, a, "{a} is not a float32 value");
    (key(a) - key(b)).unsigned_abs() as u32
}

fn assert_close(what: &str, got: &[f64], want: &[f64], max_ulps: u32) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (&g, &w)) in got.iter().zip(want).enumerate() {
        let ulps = f32_ulps(g, w);
        assert!(
            ulps <= max_ulps,
            "{what}[{k}]: got {g:e}, reference {w:e} ({ulps} float32 ulps apart)"
        );
    }
}

/// One step to replay: action, then what the reference reported.
struct Expected<'a> {
    action: usize,
    obs: &'a [f64],
    reward: &'a [f64],
    terminated: bool,
    /// `None`: not recorded (the minecart trips).
    truncated: Option<bool>,
}

/// Replays `steps` from `reset(Some(0))`; after the last step the episode
/// must be over and a further step refused.
fn replay(
    name: &str,
    env: &mut dyn MoEnv,
    reset_obs: Option<&[f64]>,
    steps: &[Expected<'_>],
    max_ulps: u32,
) {
    let spec = env.spec().clone();
    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; spec.reward_dim()];
    env.reset(Some(0), &mut obs).unwrap();
    if let Some(want) = reset_obs {
        assert_close(&format!("{name} reset obs"), &obs, want, max_ulps);
    }
    for (t, s) in steps.iter().enumerate() {
        let info = env
            .step(Action::Discrete(s.action), &mut obs, &mut reward)
            .unwrap_or_else(|e| panic!("{name} step {t}: {e}"));
        assert_close(&format!("{name} step {t} obs"), &obs, s.obs, max_ulps);
        assert_close(
            &format!("{name} step {t} reward"),
            &reward,
            s.reward,
            max_ulps,
        );
        assert_eq!(info.terminated, s.terminated, "{name} step {t} terminated");
        if let Some(truncated) = s.truncated {
            assert_eq!(info.truncated, truncated, "{name} step {t} truncated");
        }
        assert_eq!(
            info.done(),
            t + 1 == steps.len(),
            "{name} step {t}: episode end"
        );
    }
    let again = env.step(Action::Discrete(0), &mut obs, &mut reward);
    assert!(
        matches!(again, Err(EnvError::NeedsReset { .. })),
        "{name}: a step after the end must ask for a reset, got {again:?}"
    );
}

#[test]
fn grid_world_trajectories_match_mo_gymnasium_exactly() {
    assert!(reference::TRAJECTORIES.len() >= 16);
    for traj in reference::TRAJECTORIES {
        let mut env = make(traj.id, options(traj.options)).unwrap();
        let steps: Vec<Expected<'_>> = traj
            .steps
            .iter()
            .map(|s| Expected {
                action: s.action,
                obs: s.obs,
                reward: s.reward,
                terminated: s.terminated,
                truncated: Some(s.truncated),
            })
            .collect();
        replay(traj.name, env.as_mut(), Some(traj.reset_obs), &steps, 0);
    }
}

#[test]
fn mountain_car_trajectories_match_mo_gymnasium() {
    // Both start at rest at a fixed position, as the reference did with
    // `reset(options={"low": p, "high": p})`.
    let cases = [
        ("pump", "-0.5", reference::MOUNTAINCAR_PUMP),
        ("reverse_wall", "0.45", reference::MOUNTAINCAR_REVERSE_WALL),
    ];
    for (name, start, recorded) in cases {
        let opts = options(&[("reset_low", start), ("reset_high", start)]);
        let mut env = make("mo-mountaincar-v0", opts).unwrap();
        let start: f64 = start.parse().unwrap();
        let steps: Vec<Expected<'_>> = recorded
            .iter()
            .map(|(a, o, r, term, trunc)| Expected {
                action: *a,
                obs: o,
                reward: r,
                terminated: *term,
                truncated: Some(*trunc),
            })
            .collect();
        replay(
            name,
            env.as_mut(),
            Some(&[start as f32 as f64, 0.0]),
            &steps,
            1,
        );
    }
    // The recordings cover the goal, the left wall and the time limit.
    let (_, last, _, term, _) = reference::MOUNTAINCAR_PUMP[reference::MOUNTAINCAR_PUMP.len() - 1];
    assert!(term && last[0] >= 0.5);
    assert!(
        reference::MOUNTAINCAR_REVERSE_WALL
            .iter()
            .any(|(_, o, ..)| o[0] == -1.2f32 as f64 && o[1] == 0.0)
    );
    assert_eq!(reference::MOUNTAINCAR_REVERSE_WALL.len(), 200);
}

#[test]
fn minecart_trajectories_match_mo_gymnasium() {
    let cases = [
        (
            "deterministic_trip",
            "minecart-deterministic-v0",
            reference::MINECART_DETERMINISTIC_TRIP,
        ),
        // No mining in this one, so the random variant is deterministic.
        ("wall_trip", "minecart-v0", reference::MINECART_WALL_TRIP),
    ];
    for (name, id, recorded) in cases {
        let mut env = make(id, EnvOptions::new()).unwrap();
        let steps: Vec<Expected<'_>> = recorded
            .iter()
            .map(|(a, o, r, term)| Expected {
                action: *a,
                obs: o,
                reward: r,
                terminated: *term,
                truncated: None,
            })
            .collect();
        replay(name, env.as_mut(), None, &steps, 1);
    }
}

#[test]
fn spaces_and_limits_match_mo_gymnasium() {
    for want in reference::SPACES {
        let env = make(want.id, EnvOptions::new()).unwrap();
        let spec = env.spec();
        assert_eq!(spec.id, want.id);
        assert_eq!(spec.obs_space.low, want.obs_low, "{} obs low", want.id);
        assert_eq!(spec.obs_space.high, want.obs_high, "{} obs high", want.id);
        assert_eq!(
            spec.action_space,
            ActionSpace::Discrete { n: want.actions },
            "{}",
            want.id
        );
        assert_eq!(spec.reward_dim(), want.reward_dim, "{}", want.id);
        assert_eq!(
            spec.ref_point.len(),
            want.reward_dim,
            "{} ref point",
            want.id
        );
        assert_eq!(
            spec.max_episode_steps, want.max_episode_steps,
            "{}",
            want.id
        );
    }
}

fn assert_fronts_equal<const D: usize>(what: &str, got: &[[f64; D]], want: &[[f64; D]]) {
    let sorted = |f: &[[f64; D]]| {
        let mut v = f.to_vec();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    };
    let (got, want) = (sorted(got), sorted(want));
    assert_eq!(got.len(), want.len(), "{what}: number of points");
    for (g, w) in got.iter().zip(&want) {
        for k in 0..D {
            let scale = w[k].abs().max(1.0);
            assert!(
                (g[k] - w[k]).abs() <= 1e-12 * scale,
                "{what}: {g:?} vs reference {w:?}"
            );
        }
    }
}

#[test]
fn dst_true_fronts_match_mo_gymnasium() {
    // γ = 1: MO-Gymnasium's CONVEX_FRONT / CONCAVE_FRONT tables, exactly.
    let convex = deep_sea_treasure::pareto_front(DstMap::Convex, 1.0);
    assert_eq!(convex, reference::DST_FRONT_GAMMA_1.to_vec());
    assert_eq!(convex, deep_sea_treasure::CONVEX_FRONT.to_vec());
    let concave = deep_sea_treasure::pareto_front(DstMap::Concave, 1.0);
    assert_eq!(concave, reference::DST_CONCAVE_FRONT_GAMMA_1.to_vec());
    assert_fronts_equal(
        "DST γ=0.99",
        &deep_sea_treasure::pareto_front(DstMap::Convex, 0.99),
        &reference::DST_FRONT_GAMMA_099,
    );
}

#[test]
fn fruit_tree_true_front_matches_mo_gymnasium() {
    let front = fruit_tree::pareto_front(6, 1.0).unwrap();
    assert_eq!(front, reference::FRUIT_TREE_FRONT_DEPTH_6.to_vec());
    // The reference discounts every fruit by γ^(depth−1).
    let discounted = fruit_tree::pareto_front(6, 0.99).unwrap();
    let factor = 0.99f64.powi(5);
    for (d, f) in discounted.iter().zip(&reference::FRUIT_TREE_FRONT_DEPTH_6) {
        for k in 0..6 {
            assert!((d[k] - f[k] * factor).abs() <= 1e-12 * f[k].abs().max(1.0));
        }
    }
    assert!(fruit_tree::pareto_front(4, 1.0).is_none());
}

#[test]
fn resource_gathering_front_matches_mo_gymnasium() {
    assert_fronts_equal(
        "RG γ=1",
        &resource_gathering::pareto_front(1.0),
        &reference::RESOURCE_GATHERING_FRONT_GAMMA_1,
    );
    assert_fronts_equal(
        "RG γ=0.99",
        &resource_gathering::pareto_front(0.99),
        &reference::RESOURCE_GATHERING_FRONT_GAMMA_099,
    );
}

#[test]
fn minecart_front_matches_mo_gymnasium() {
    let env = Minecart::new(false, 4, true).unwrap();
    // The reference builds these with SciPy's normal CDF/PDF; ours with libm's
    // erf: 1e-9 relative covers that, and a wrong pattern is off by ≥ 1e-3.
    for (gamma, want) in [
        (1.0, &reference::MINECART_FRONT_GAMMA_1[..]),
        (0.99, &reference::MINECART_FRONT_GAMMA_099[..]),
    ] {
        let mut got = env.pareto_front(gamma, true);
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(got.len(), want.len(), "γ={gamma}");
        for (g, w) in got.iter().zip(want) {
            for k in 0..3 {
                assert!(
                    (g[k] - w[k]).abs() <= 1e-9 * w[k].abs().max(1.0),
                    "γ={gamma}: {g:?} vs {w:?}"
                );
            }
        }
    }
}

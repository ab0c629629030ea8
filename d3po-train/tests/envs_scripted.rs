//! The native environments on scripted episodes whose rewards are known by
//! hand, their episode limits (termination vs. truncation), seeding, and
//! bad input. Everything goes through the registry, as a user would.

use d3po_train::env::deep_sea_treasure::{self, DstMap};
use d3po_train::env::{
    Action, EnvError, EnvOptions, MoEnv, StepInfo, fruit_tree, ids, make, resource_gathering,
};

/// Runs `actions` from a reset with `seed`; returns every step's
/// observation, reward and flags.
fn run(
    env: &mut dyn MoEnv,
    seed: Option<u64>,
    actions: &[usize],
) -> Vec<(Vec<f64>, Vec<f64>, StepInfo)> {
    let spec = env.spec().clone();
    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; spec.reward_dim()];
    env.reset(seed, &mut obs).unwrap();
    let mut out = Vec::new();
    for &a in actions {
        let info = env
            .step(Action::Discrete(a), &mut obs, &mut reward)
            .unwrap();
        out.push((obs.clone(), reward.clone(), info));
        if info.done() {
            break;
        }
    }
    out
}

fn sum(steps: &[(Vec<f64>, Vec<f64>, StepInfo)]) -> Vec<f64> {
    let mut total = vec![0.0; steps[0].1.len()];
    for (_, r, _) in steps {
        total.iter_mut().zip(r).for_each(|(t, x)| *t += x);
    }
    total
}

const UP: usize = 0;
const DOWN: usize = 1;
const LEFT: usize = 2;
const RIGHT: usize = 3;

#[test]
fn dst_first_treasure_is_one_step_down() {
    let mut env = make("deep-sea-treasure-v0", EnvOptions::new()).unwrap();
    let steps = run(env.as_mut(), Some(0), &[DOWN]);
    assert_eq!(steps.len(), 1);
    let (obs, reward, info) = &steps[0];
    assert_eq!(obs, &[1.0, 0.0]);
    // The treasure arrives as float32, like the reference's reward array.
    assert_eq!(reward, &[0.7f32 as f64, -1.0]);
    assert!(info.terminated && !info.truncated);
}

#[test]
fn dst_every_treasure_by_its_shortest_path_gives_the_front() {
    // Treasure cells (row, column) of the convex map, read off the map of
    // Yang et al. (2019): each sits on top of a rock column with open water
    // above it, so "right c times, then down r times" is a shortest path of
    // r + c steps.
    let cells = [
        (1, 0),
        (2, 1),
        (3, 2),
        (4, 3),
        (4, 4),
        (4, 5),
        (7, 6),
        (7, 7),
        (9, 8),
        (10, 9),
    ];
    let front = deep_sea_treasure::pareto_front(DstMap::Convex, 1.0);
    let front_099 = deep_sea_treasure::pareto_front(DstMap::Convex, 0.99);
    let mut env = make("deep-sea-treasure-v0", EnvOptions::new()).unwrap();
    for (k, &(r, c)) in cells.iter().enumerate() {
        let actions: Vec<usize> = [vec![RIGHT; c], vec![DOWN; r]].concat();
        let steps = run(env.as_mut(), None, &actions);
        assert_eq!(steps.len(), r + c, "treasure {k}");
        let last = &steps[steps.len() - 1];
        assert!(last.2.terminated && !last.2.truncated);
        assert_eq!(last.0, [r as f64, c as f64]);
        // Undiscounted: [treasure, −steps], the front point itself.
        let ret = sum(&steps);
        assert_eq!(ret, [front[k][0] as f32 as f64, front[k][1]]);
        // Discounted at 0.99 by hand: Σ_t γ^t r_t.
        let mut disc = [0.0; 2];
        for (t, (_, rew, _)) in steps.iter().enumerate() {
            let g = 0.99f64.powi(t as i32);
            disc[0] += g * rew[0];
            disc[1] += g * rew[1];
        }
        // The f32 treasure differs from the table's decimal by < 1e-6.
        assert!((disc[0] - front_099[k][0]).abs() < 1e-5, "treasure {k}");
        assert!((disc[1] - front_099[k][1]).abs() < 1e-12, "treasure {k}");
    }
}

#[test]
fn dst_time_limit_truncates_at_100_and_both_flags_can_be_set() {
    let mut env = make("deep-sea-treasure-v0", EnvOptions::new()).unwrap();
    let steps = run(env.as_mut(), Some(0), &[UP; 150]);
    assert_eq!(steps.len(), 100);
    assert!(steps[..99].iter().all(|s| !s.2.done()));
    assert_eq!(
        steps[99].2,
        StepInfo {
            terminated: false,
            truncated: true
        }
    );
    assert_eq!(sum(&steps), [0.0, -100.0]);
    // A one-step limit and a one-step episode: terminated and truncated.
    let mut env = make(
        "deep-sea-treasure-v0",
        EnvOptions::new().with("max_episode_steps", 1),
    )
    .unwrap();
    let steps = run(env.as_mut(), Some(0), &[DOWN]);
    assert_eq!(
        steps[0].2,
        StepInfo {
            terminated: true,
            truncated: true
        }
    );
    // Without a limit the submarine may idle past 100 steps.
    let mut env = make(
        "deep-sea-treasure-v0",
        EnvOptions::new().with("max_episode_steps", "none"),
    )
    .unwrap();
    assert_eq!(run(env.as_mut(), Some(0), &[UP; 150]).len(), 150);
}

#[test]
fn fruit_tree_every_leaf_gives_its_fruit_after_six_steps() {
    let fruits = fruit_tree::fruits(6).unwrap();
    assert_eq!(fruits.len(), 64);
    // First fruit of the depth-6 table in MO-Gymnasium's source.
    assert_eq!(
        fruits[0],
        [
            0.26745039, 3.54435815, 4.39088762, 0.5898826, 7.7984232, 2.63110921
        ]
    );
    let mut env = make("fruit-tree-v0", EnvOptions::new()).unwrap();
    for (leaf, fruit) in fruits.iter().enumerate() {
        // The path to leaf i is its binary expansion, most significant bit first.
        let actions: Vec<usize> = (0..6).rev().map(|b| (leaf >> b) & 1).collect();
        let steps = run(env.as_mut(), None, &actions);
        assert_eq!(steps.len(), 6);
        for (t, (obs, reward, info)) in steps.iter().enumerate() {
            assert_eq!(obs[0], (t + 1) as f64);
            assert_eq!(obs[1], (leaf >> (5 - t)) as f64);
            assert_eq!(info.terminated, t == 5);
            assert!(!info.truncated);
            if t < 5 {
                assert!(reward.iter().all(|&x| x == 0.0));
            } else {
                let want: Vec<f64> = fruit.iter().map(|&x| x as f32 as f64).collect();
                assert_eq!(reward, &want, "leaf {leaf}");
            }
        }
    }
    // Depths 5 and 7 are options; other depths are refused.
    for depth in [5, 7] {
        let mut env = make("fruit-tree-v0", EnvOptions::new().with("depth", depth)).unwrap();
        assert_eq!(run(env.as_mut(), None, &[0; 10]).len(), depth);
    }
    let err = make("fruit-tree-v0", EnvOptions::new().with("depth", 8)).err();
    assert!(matches!(err, Some(EnvError::BadOption { .. })), "{err:?}");
}

#[test]
fn resource_gathering_scripted_returns() {
    let mut env = make("resource-gathering-v0", EnvOptions::new()).unwrap();
    // Gold: home (4,2) → (4,1) → up to (0,1) → gold (0,2) → the same way back.
    let gold = [
        vec![LEFT],
        vec![UP; 4],
        vec![RIGHT, LEFT],
        vec![DOWN; 4],
        vec![RIGHT],
    ]
    .concat();
    let steps = run(env.as_mut(), Some(1), &gold);
    assert_eq!(steps.len(), 12);
    assert_eq!(steps[5].0, [0.0, 2.0, 1.0, 0.0], "holding the gold");
    assert_eq!(steps[11].1, [0.0, 1.0, 0.0]);
    assert!(steps[11].2.terminated);
    assert_eq!(sum(&steps), [0.0, 1.0, 0.0]);
    // Both, avoiding the enemies at (1,2) and (0,3): gold, down to row 2,
    // across to column 4, up to the gem (1,4), down and home: 18 steps.
    let both = [
        vec![LEFT],
        vec![UP; 4],
        vec![RIGHT, LEFT, DOWN, DOWN, RIGHT, RIGHT, RIGHT, UP],
        vec![DOWN; 3],
        vec![LEFT; 2],
    ]
    .concat();
    let steps = run(env.as_mut(), Some(1), &both);
    assert_eq!(steps.len(), 18);
    assert_eq!(steps[12].0, [1.0, 4.0, 1.0, 1.0], "holding both");
    assert_eq!(sum(&steps), [0.0, 1.0, 1.0]);
    // A bump at home ends the episode empty-handed.
    let steps = run(env.as_mut(), Some(1), &[DOWN]);
    assert_eq!(steps.len(), 1);
    assert_eq!(steps[0].1, [0.0, 0.0, 0.0]);
    assert!(steps[0].2.terminated);
    // Walking into the corner until the 100-step limit.
    let steps = run(env.as_mut(), Some(1), &[LEFT; 120]);
    assert_eq!(steps.len(), 100);
    assert_eq!(
        steps[99].2,
        StepInfo {
            terminated: false,
            truncated: true
        }
    );
    assert_eq!(steps[99].0, [4.0, 0.0, 0.0, 0.0]);
}

#[test]
fn resource_gathering_enemies_kill_with_probability_one_tenth_per_step() {
    let mut env = make("resource-gathering-v0", EnvOptions::new()).unwrap();
    // To E2 at (0,3): right, up ×4 (arrival at step 5), then bump the top
    // wall 4 times: 5 draws on the enemy cell, survival 0.9^5 ≈ 0.590.
    let path = [vec![RIGHT], vec![UP; 8]].concat();
    let n = 4000;
    let (mut killed_on_arrival, mut survived) = (0, 0);
    for seed in 0..n {
        let steps = run(env.as_mut(), Some(seed), &path);
        let last = &steps[steps.len() - 1];
        if last.2.terminated {
            assert_eq!(last.1, [-1.0, 0.0, 0.0]);
            assert_eq!(&last.0[..2], &[0.0, 3.0], "killed on the enemy cell");
            killed_on_arrival += usize::from(steps.len() == 5);
        } else {
            survived += 1;
        }
    }
    // Binomial standard deviations: 0.0047 and 0.0078; 5σ bounds (the seeds
    // are fixed, so this is deterministic, not flaky).
    let p1 = killed_on_arrival as f64 / n as f64;
    let p5 = survived as f64 / n as f64;
    assert!((p1 - 0.1).abs() < 0.024, "killed on arrival: {p1}");
    assert!((p5 - 0.9f64.powi(5)).abs() < 0.04, "survived 5 draws: {p5}");
    // The expected-return front is what the strategies give by hand at γ=1.
    assert_eq!(resource_gathering::pareto_front(1.0).len(), 3);
}

#[test]
fn mountain_car_time_penalty_and_action_penalties() {
    let mut env = make("mo-mountaincar-v0", EnvOptions::new()).unwrap();
    for (a, want) in [
        (0, [-1.0, -1.0, 0.0]),
        (1, [-1.0, 0.0, 0.0]),
        (2, [-1.0, 0.0, -1.0]),
    ] {
        let steps = run(env.as_mut(), Some(3), &[a; 1]);
        assert_eq!(steps[0].1, want, "action {a}");
    }
    // Idling never climbs the hill: 200 steps of −1, then the time limit.
    let steps = run(env.as_mut(), Some(3), &[1; 300]);
    assert_eq!(steps.len(), 200);
    assert_eq!(
        steps[199].2,
        StepInfo {
            terminated: false,
            truncated: true
        }
    );
    assert_eq!(sum(&steps), [-200.0, 0.0, 0.0]);
    // One step by hand from −0.5 at rest, pushing forward:
    // v = 0.001 − 0.0025·cos(−1.5) = 0.000823157, p = −0.5 + v.
    let opts = EnvOptions::new()
        .with("reset_low", -0.5)
        .with("reset_high", -0.5);
    let mut env = make("mo-mountaincar-v0", opts).unwrap();
    let steps = run(env.as_mut(), None, &[2]);
    let v = 0.001 - 0.0025 * 0.070_737_201_667_703;
    assert!((steps[0].0[1] - v).abs() < 1e-10);
    assert!((steps[0].0[0] - (-0.5 + v)).abs() < 1e-7);
    // Reset bounds off the track, or reversed, are refused.
    for (lo, hi) in [(-1.3, -0.5), (-0.4, -0.6)] {
        let opts = EnvOptions::new()
            .with("reset_low", lo)
            .with("reset_high", hi);
        assert!(matches!(
            make("mo-mountaincar-v0", opts),
            Err(EnvError::BadOption { .. })
        ));
    }
}

const MINE: usize = 0;
const ACCEL: usize = 3;
const BRAKE: usize = 4;
const TURN_LEFT: usize = 1;
const NONE: usize = 5;

#[test]
fn minecart_fuel_kinematics_and_a_full_cart() {
    let mut env = make("minecart-deterministic-v0", EnvOptions::new()).unwrap();
    let steps = run(env.as_mut(), Some(0), &[ACCEL, NONE, BRAKE, MINE]);
    // Fuel per step (frame skip 4): idle 4·0.005, + 4·0.025 accelerating,
    // + 4·0.05 mining — float32 sums, as the reference accumulates them.
    assert_eq!(steps[0].1[2], (-0.02f32 - 0.1f32) as f64);
    assert_eq!(steps[1].1[2], -0.02f32 as f64);
    assert_eq!(steps[3].1[2], (-0.02f32 - 0.2f32) as f64);
    // Four sub-steps of +0.0075 move 0.0075·(1+2+3+4) = 0.075 along 45°.
    let d = 0.075 / 2f64.sqrt();
    assert!((steps[0].0[0] - d).abs() < 1e-7 && (steps[0].0[1] - d).abs() < 1e-7);
    assert!((steps[0].0[2] - 0.03).abs() < 1e-7);
    // Braked off the mines: mining does nothing, the cart stays empty.
    assert_eq!(&steps[3].0[5..], &[0.0, 0.0]);

    // At the corner mine (0.84, 0.84; 0.2 of each ore per sub-step): one
    // mining step fills 0.4, 0.8, 1.2, then 0.3 of the 0.4 left → 0.75 each.
    let to_mine = [ACCEL, ACCEL, ACCEL, NONE, NONE, BRAKE, MINE];
    let home = [
        TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT, ACCEL, ACCEL, ACCEL,
    ];
    let actions = [&to_mine[..], &home[..], &[NONE; 40][..]].concat();
    let steps = run(env.as_mut(), Some(0), &actions);
    assert_eq!(&steps[6].0[5..], &[0.5, 0.5], "content / capacity 1.5");
    let last = &steps[steps.len() - 1];
    assert!(last.2.terminated, "the cart came home");
    assert_eq!(&last.1[..2], &[0.75, 0.75]);
    assert_eq!(&last.0[5..], &[0.0, 0.0], "sold");
}

#[test]
fn minecart_idle_in_the_base_runs_into_the_limit() {
    let mut env = make("minecart-v0", EnvOptions::new()).unwrap();
    let steps = run(env.as_mut(), Some(0), &[NONE; 1001]);
    assert_eq!(steps.len(), 1000);
    assert_eq!(
        steps[999].2,
        StepInfo {
            terminated: false,
            truncated: true
        }
    );
    let fuel = sum(&steps)[2];
    assert!(
        (fuel - (-20.0)).abs() < 1e-4,
        "1000 × −0.02 in float32: {fuel}"
    );
}

fn trajectory(id: &str, seed: Option<u64>, actions: &[usize]) -> Vec<f64> {
    let mut env = make(id, EnvOptions::new()).unwrap();
    let mut flat = Vec::new();
    // Three episodes: the first from `seed`, the others continue its stream.
    for k in 0..3 {
        for (obs, reward, info) in run(env.as_mut(), if k == 0 { seed } else { None }, actions) {
            flat.extend(obs);
            flat.extend(reward);
            flat.push(f64::from(u8::from(info.terminated)));
        }
    }
    flat
}

#[test]
fn same_seed_same_trajectory_different_seeds_differ() {
    let rg_path = [vec![RIGHT], vec![UP; 30]].concat();
    let mine = [ACCEL, ACCEL, ACCEL, NONE, NONE, BRAKE, MINE, MINE];
    let stochastic: [(&str, &[usize]); 3] = [
        ("resource-gathering-v0", &rg_path),
        ("mo-mountaincar-v0", &[2; 50]),
        ("minecart-v0", &mine),
    ];
    for (id, actions) in stochastic {
        let a = trajectory(id, Some(11), actions);
        assert_eq!(a, trajectory(id, Some(11), actions), "{id}: same seed");
        assert_ne!(a, trajectory(id, Some(12), actions), "{id}: other seed");
    }
    // Deterministic envs ignore the seed.
    let deterministic: [(&str, &[usize]); 2] = [
        ("deep-sea-treasure-v0", &[RIGHT, DOWN, DOWN]),
        ("fruit-tree-v0", &[0, 1, 1, 0, 1, 0]),
    ];
    for (id, actions) in deterministic {
        assert_eq!(
            trajectory(id, Some(1), actions),
            trajectory(id, Some(2), actions)
        );
    }
}

#[test]
fn bad_discrete_actions_are_errors_and_do_not_move_the_env() {
    let mut env = make("deep-sea-treasure-v0", EnvOptions::new()).unwrap();
    let (mut obs, mut reward) = ([0.0; 2], [0.0; 2]);
    env.reset(Some(0), &mut obs).unwrap();
    let err = env
        .step(Action::Discrete(4), &mut obs, &mut reward)
        .unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }));
    assert!(err.to_string().contains("out of range"), "{err}");
    let err = env
        .step(Action::Continuous(&[1.0]), &mut obs, &mut reward)
        .unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    // A wrong buffer is an error too, not a panic.
    let err = env.step(Action::Discrete(1), &mut [0.0; 3], &mut reward);
    assert!(err.is_err());
    // None of these counted as steps: a 1-step limit still allows one move.
    let mut env = make(
        "deep-sea-treasure-v0",
        EnvOptions::new().with("max_episode_steps", 1),
    )
    .unwrap();
    env.reset(Some(0), &mut obs).unwrap();
    assert!(
        env.step(Action::Discrete(9), &mut obs, &mut reward)
            .is_err()
    );
    let info = env
        .step(Action::Discrete(RIGHT), &mut obs, &mut reward)
        .unwrap();
    assert_eq!(obs, [0.0, 1.0]);
    assert!(info.truncated);
    // Stepping before reset asks for one.
    let mut env = make("fruit-tree-v0", EnvOptions::new()).unwrap();
    let err = env.step(Action::Discrete(0), &mut obs, &mut [0.0; 6]);
    assert!(matches!(err, Err(EnvError::NeedsReset { .. })));
}

#[test]
fn continuous_actions_are_clipped_and_nan_or_wrong_length_refused() {
    // building-9d is the continuous env: Box[-1, 1]^23.
    let mut env = make("building-9d", EnvOptions::new()).unwrap();
    let spec = env.spec().clone();
    let dim = spec.action_space.len();
    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; spec.reward_dim()];
    let step = |env: &mut dyn MoEnv, a: &[f64], obs: &mut [f64], reward: &mut [f64]| {
        env.reset(Some(0), obs).unwrap();
        env.step(Action::Continuous(a), obs, reward)
    };
    step(env.as_mut(), &vec![1.0; dim], &mut obs, &mut reward).unwrap();
    let (obs_at_bound, reward_at_bound) = (obs.clone(), reward.clone());
    step(env.as_mut(), &vec![7.5; dim], &mut obs, &mut reward).unwrap();
    assert_eq!(
        (&obs, &reward),
        (&obs_at_bound, &reward_at_bound),
        "7.5 clips to 1"
    );

    let mut nan = vec![0.0; dim];
    nan[3] = f64::NAN;
    let err = step(env.as_mut(), &nan, &mut obs, &mut reward).unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    assert!(err.to_string().contains("NaN"), "{err}");
    let err = step(env.as_mut(), &vec![0.0; dim - 1], &mut obs, &mut reward).unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    assert!(err.to_string().contains(&dim.to_string()), "{err}");
    let err = step(env.as_mut(), &[], &mut obs, &mut reward).unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    env.reset(Some(0), &mut obs).unwrap();
    let err = env
        .step(Action::Discrete(0), &mut obs, &mut reward)
        .unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
}

#[test]
fn unknown_ids_and_options_are_clear_errors() {
    let err = make("deep-sea-treasure-v9", EnvOptions::new())
        .err()
        .unwrap();
    let text = err.to_string();
    assert!(text.contains("deep-sea-treasure-v9"), "{text}");
    for id in ids() {
        assert!(text.contains(id), "{text} should list {id}");
    }
    let expected = [
        "deep-sea-treasure-v0",
        "fruit-tree-v0",
        "resource-gathering-v0",
        "minecart-v0",
        "mo-mountaincar-v0",
        "building-9d",
    ];
    for id in expected {
        assert!(ids().contains(&id), "{id} is registered");
    }
    let err = make("fruit-tree-v0", EnvOptions::new().with("colour", "red"))
        .err()
        .unwrap();
    let text = err.to_string();
    assert!(text.contains("colour") && text.contains("depth"), "{text}");
    let err = make("minecart-v0", EnvOptions::new().with("frame_skip", "lots"))
        .err()
        .unwrap();
    assert!(err.to_string().contains("frame_skip=lots"), "{err}");
    assert!(EnvOptions::parse(&["depth"]).is_err(), "not key=value");
}

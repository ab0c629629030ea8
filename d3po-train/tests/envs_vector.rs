//! The vector env: N copies stepped together, same-step auto-reset, episode
//! statistics (undiscounted and discounted returns, length) against
//! episodes computed by hand, and the final observation of a truncated
//! episode kept for bootstrapping.

use d3po_train::env::{BatchActions, EnvError, EnvOptions, MoEnv, VectorEnv, make};

const DOWN: usize = 1;
const RIGHT: usize = 3;

/// Three DST copies with a 5-step limit and γ = 0.9 for the statistics.
fn dst3() -> VectorEnv {
    let opts = EnvOptions::new().with("max_episode_steps", 5);
    VectorEnv::make("deep-sea-treasure-v0", &opts, 3, 0.9).unwrap()
}

/// Env 0 dives for 0.7 (1-step episodes), env 1 takes the 3-step path to
/// 8.2, env 2 swims right until the 5-step limit truncates it.
fn actions(t: usize) -> [usize; 3] {
    [DOWN, [RIGHT, DOWN, DOWN][t % 3], RIGHT]
}

#[test]
fn three_dst_copies_auto_reset_and_report_hand_computed_statistics() {
    let mut v = dst3();
    assert_eq!(v.num_envs(), 3);
    assert_eq!(v.spec().max_episode_steps, Some(5));
    assert_eq!(v.reset(Some(0)).unwrap(), &[0.0; 6]);
    let t07 = 0.7f32 as f64;
    let t82 = 8.2f32 as f64;
    for t in 0..6 {
        v.step(BatchActions::Discrete(&actions(t))).unwrap();
        let finished: Vec<_> = v.finished().collect();

        // Env 0: every step is a whole episode of one step.
        assert!(v.terminated()[0] && !v.truncated()[0]);
        assert_eq!(&v.rewards()[0..2], &[t07, -1.0]);
        assert_eq!(
            &v.obs()[0..2],
            &[0.0, 0.0],
            "env 0 was reset in the same step"
        );
        assert_eq!(v.final_obs(0), Some(&[1.0, 0.0][..]));
        let s0 = finished.iter().find(|s| s.env == 0).unwrap();
        assert_eq!(
            (s0.ret, s0.disc_ret, s0.len),
            (&[t07, -1.0][..], &[t07, -1.0][..], 1)
        );

        // Env 1: ends on steps 2 and 5 with [8.2, −3]; discounted by hand:
        // [0.9²·8.2, −(1 + 0.9 + 0.81)].
        let ends1 = t % 3 == 2;
        assert_eq!(v.done(1), ends1);
        assert_eq!(v.final_obs(1).is_some(), ends1);
        if ends1 {
            assert!(v.terminated()[1] && !v.truncated()[1]);
            assert_eq!(v.final_obs(1), Some(&[2.0, 1.0][..]));
            let s1 = finished.iter().find(|s| s.env == 1).unwrap();
            assert_eq!(s1.ret, &[t82, -3.0]);
            assert!((s1.disc_ret[0] - 0.81 * t82).abs() < 1e-12);
            assert!((s1.disc_ret[1] + 2.71).abs() < 1e-12);
            assert_eq!(s1.len, 3);
        } else {
            assert!(finished.iter().all(|s| s.env != 1));
        }

        // Env 2: truncated on step 5 at column 5; the batch already holds
        // the reset observation, the final one is kept for bootstrapping.
        let ends2 = t == 4;
        assert_eq!(v.truncated()[2], ends2);
        assert!(!v.terminated()[2]);
        if ends2 {
            assert_eq!(v.final_obs(2), Some(&[0.0, 5.0][..]));
            assert_eq!(&v.obs()[4..6], &[0.0, 0.0]);
            let s2 = finished.iter().find(|s| s.env == 2).unwrap();
            assert_eq!(s2.ret, &[0.0, -5.0]);
            // −(1 + 0.9 + 0.81 + 0.729 + 0.6561)
            assert!((s2.disc_ret[1] + 4.0951).abs() < 1e-12);
            assert_eq!(s2.len, 5);
        } else {
            assert_eq!(v.final_obs(2), None);
            let col = if t < 4 { t + 1 } else { t - 4 };
            assert_eq!(&v.obs()[4..6], &[0.0, col as f64]);
        }
    }
    // 6 + 2 + 1 episodes in 6 steps.
    assert_eq!(v.episodes_finished(), 9);
}

#[test]
fn a_bad_batch_moves_no_env() {
    let mut v = dst3();
    assert!(matches!(
        v.step(BatchActions::Discrete(&[0, 0, 0])),
        Err(EnvError::NeedsReset { .. })
    ));
    v.reset(None).unwrap();
    v.step(BatchActions::Discrete(&[RIGHT; 3])).unwrap();
    let before = v.obs().to_vec();
    for bad in [&[RIGHT, RIGHT][..], &[RIGHT, 4, RIGHT][..]] {
        let err = v.step(BatchActions::Discrete(bad)).unwrap_err();
        assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    }
    let err = v.step(BatchActions::Continuous(&[0.0; 3])).unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    assert_eq!(v.obs(), &before[..]);
    // The episodes go on as if nothing happened: 4 more steps right truncate.
    for _ in 0..4 {
        v.step(BatchActions::Discrete(&[RIGHT; 3])).unwrap();
    }
    assert!(v.truncated().iter().all(|&t| t));
    assert!(v.finished().all(|s| s.len == 5));
}

#[test]
fn env_i_is_seeded_with_seed_plus_i() {
    let mut v = VectorEnv::make("mo-mountaincar-v0", &EnvOptions::new(), 4, 0.99).unwrap();
    let batch = v.reset(Some(100)).unwrap().to_vec();
    for i in 0..4 {
        let mut env = make("mo-mountaincar-v0", EnvOptions::new()).unwrap();
        let mut obs = [0.0; 2];
        env.reset(Some(100 + i as u64), &mut obs).unwrap();
        assert_eq!(&batch[2 * i..2 * i + 2], &obs, "env {i}");
    }
    assert_ne!(batch[0], batch[2], "different seeds, different starts");
}

#[test]
fn auto_reset_continues_each_env_stream() {
    // One env, idling into the 200-step limit twice: the second start is
    // what a single env gives after reset(Some(5)) then reset(None).
    let mut v = VectorEnv::make("mo-mountaincar-v0", &EnvOptions::new(), 1, 1.0).unwrap();
    v.reset(Some(5)).unwrap();
    for _ in 0..200 {
        v.step(BatchActions::Discrete(&[1])).unwrap();
    }
    let stats: Vec<_> = v.finished().map(|s| (s.ret.to_vec(), s.len)).collect();
    assert_eq!(stats, vec![(vec![-200.0, 0.0, 0.0], 200)]);
    let mut env = make("mo-mountaincar-v0", EnvOptions::new()).unwrap();
    let mut obs = [0.0; 2];
    env.reset(Some(5), &mut obs).unwrap();
    env.reset(None, &mut obs).unwrap();
    assert_eq!(v.obs(), &obs);
}

#[test]
fn continuous_batches_are_checked_before_stepping() {
    let mut v = VectorEnv::make("building-9d", &EnvOptions::new(), 2, 1.0).unwrap();
    let dim = v.spec().action_space.len();
    v.reset(Some(0)).unwrap();
    let before = v.obs().to_vec();
    let mut actions = vec![0.0; 2 * dim];
    actions[dim + 1] = f64::NAN;
    let err = v.step(BatchActions::Continuous(&actions)).unwrap_err();
    assert!(err.to_string().contains("env 1"), "{err}");
    let err = v
        .step(BatchActions::Continuous(&actions[..dim]))
        .unwrap_err();
    assert!(matches!(err, EnvError::BadAction { .. }), "{err}");
    assert_eq!(v.obs(), &before[..]);
    actions[dim + 1] = 0.0;
    v.step(BatchActions::Continuous(&actions)).unwrap();
    assert_eq!(v.rewards().len(), 2 * v.spec().reward_dim());
}

#[test]
fn construction_errors() {
    assert!(VectorEnv::new(Vec::new(), 0.99).is_err());
    let opts = EnvOptions::new();
    assert!(matches!(
        VectorEnv::make("deep-sea-treasure-v0", &opts, 2, 1.5),
        Err(EnvError::BadOption { .. })
    ));
    let mixed: Vec<Box<dyn MoEnv>> = vec![
        make("deep-sea-treasure-v0", EnvOptions::new()).unwrap(),
        make("resource-gathering-v0", EnvOptions::new()).unwrap(),
    ];
    let err = VectorEnv::new(mixed, 0.99).err().unwrap();
    assert!(err.to_string().contains("does not match"), "{err}");
    assert!(matches!(
        VectorEnv::make("nope-v0", &opts, 2, 0.99),
        Err(EnvError::UnknownId { .. })
    ));
}

//! The learner end to end: short seeded runs learn the known fronts, the
//! exported model acts like the trainer's actor, and a seed reproduces a run.

use d3po_train::algo::trainer::{RunSpec, Trainer};
use d3po_train::algo::{ActionSquash, Config, Preset, Scalarization};
use d3po_train::env::deep_sea_treasure::{DstMap, pareto_front};
use d3po_train::env::{ActionSpace, EnvOptions};
use d3po_train::eval::hypervolume::hypervolume;
use d3po_train::eval::policy_eval::Protocol;

fn trainer(env: &str, seed: u64, cfg: Config) -> Trainer {
    let run = RunSpec {
        env_id: env.into(),
        env_options: EnvOptions::default(),
        total_steps: 0,
        seed,
    };
    Trainer::new(cfg, run).unwrap()
}

fn train(t: &mut Trainer, steps: u64) {
    while t.steps < steps {
        t.iterate().unwrap();
    }
}

/// DST (convex map): the discounted (γ = 0.99) true front has HV 360.40 at
/// the env's reference point (0, −25). A policy that only ever takes the
/// nearest treasure scores 0.7 · 24 = 16.8; reaching 90% needs the far,
/// valuable treasures. 20 480 steps (40 updates) of the paper preset take a few
/// seconds; seeds 1–3 all reached the full front when this was written.
#[test]
fn deep_sea_treasure_learns_most_of_the_front() {
    let front = pareto_front(DstMap::Convex, 0.99);
    let best = hypervolume(&front, &[0.0, -25.0]).unwrap();
    for seed in [1, 2] {
        let mut t = trainer("deep-sea-treasure-v0", seed, Config::preset(Preset::Paper));
        train(&mut t, 20_480);
        let report = t.evaluate(&Protocol::paper(99), 32, 1).unwrap();
        let hv = report.metrics.hv.value;
        assert!(
            hv >= 0.9 * best,
            "seed {seed}: HV {hv} < 90% of the true front's {best}"
        );
    }
}

/// Fruit tree (depth 6, γ = 1): 64 leaves, all Pareto-optimal. A policy that
/// ignored ω would reach one leaf, at best HV 3032.7; the learned front must
/// beat that by 10% (ω changes the leaf reached). A weak bar, stated as it
/// is: when written, seeds 1 and 2 gave 3718 and 3699 after 40 960 steps
/// (5 and 4 distinct leaves; the true front's HV is 12 575.87).
#[test]
fn fruit_tree_front_beats_any_single_leaf() {
    let front = d3po_train::env::fruit_tree::pareto_front(6, 1.0).unwrap();
    let reference = [0.0; 6];
    let best = hypervolume(&front, &reference).unwrap();
    let one_leaf = front
        .iter()
        .map(|p| hypervolume(&[*p], &reference).unwrap())
        .fold(0.0, f64::max);
    let mut t = trainer("fruit-tree-v0", 1, Config::preset(Preset::Paper));
    train(&mut t, 40_960);
    let hv = t
        .evaluate(&Protocol::paper(99), 32, 1)
        .unwrap()
        .metrics
        .hv
        .value;
    assert!(
        hv >= 1.1 * one_leaf && hv <= best * (1.0 + 1e-9),
        "HV {hv}: best single leaf {one_leaf}, true front {best}"
    );
}

/// building-9d improves on its untrained ("do nothing") policy. Setting:
/// tanh-squashed actions, 512 steps per env (minibatch 64), 501 760 steps,
/// evaluation 16 energy ω × 1 episode with the paper's protocol. Measured
/// when written (seed 21): HV 4.64e31 → 5.61e31, EU 3378 → 3403; longer runs
/// then decline as the std shrinks and the approx-KL grows (see the issue
/// note), which is why this checks the improvement at this budget.
#[test]
fn building_improves_on_the_untrained_policy() {
    let mut cfg = Config::preset(Preset::Paper);
    cfg.action_squash = ActionSquash::Tanh;
    cfg.rollout_steps = 512;
    let mut t = trainer("building-9d", 21, cfg);
    let protocol = Protocol::paper(21u64.wrapping_add(1_000_003));
    let before = t.evaluate(&protocol, 16, 1).unwrap().metrics;
    train(&mut t, 501_760);
    let after = t.evaluate(&protocol, 16, 1).unwrap().metrics;
    assert!(
        after.hv.value > 1.1 * before.hv.value,
        "HV {:e} → {:e}",
        before.hv.value,
        after.hv.value
    );
    assert!(after.eu > before.eu, "EU {} → {}", before.eu, after.eu);
}

/// d3po-infer running the exported file gives the trainer's deterministic
/// action (mean clipped, or tanh-squashed, to the bounds) within f32
/// summation-order and fast-tanh noise.
#[test]
fn exported_model_acts_like_the_trainer() {
    for squash in [ActionSquash::Clip, ActionSquash::Tanh] {
        let mut cfg = Config::preset(Preset::Paper);
        cfg.action_squash = squash;
        let mut t = trainer("building-9d", 5, cfg);
        train(&mut t, 1024);
        let bytes = t.export().unwrap();
        let mut storage = vec![0f32; bytes.len() / 4];
        let policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage).unwrap();
        let spec = t.spec.clone();
        let ActionSpace::Box(bounds) = &spec.action_space else {
            panic!("building-9d is continuous")
        };
        let (od, d) = (spec.obs_dim(), spec.reward_dim());
        let mut worst = 0.0f64;
        for k in 0..20 {
            let obs: Vec<f64> = (0..od)
                .map(|i| 18.0 + ((i * 7 + k * 13) % 17) as f64 * 0.5)
                .collect();
            let mut omega: Vec<f32> = (0..d).map(|i| 1.0 + ((i + k) % 4) as f32).collect();
            let sum: f32 = omega.iter().sum();
            omega.iter_mut().for_each(|w| *w /= sum);
            let mut norm = obs.clone();
            t.obs_rms.normalize(&mut norm, t.cfg.clip_norm);
            let x: Vec<f32> = norm
                .iter()
                .map(|&v| v as f32)
                .chain(omega.iter().copied())
                .collect();
            let mut cache = Default::default();
            let mean = t.learner.actor.forward(&x, 1, &mut cache).to_vec();
            let obs32: Vec<f32> = obs.iter().map(|&v| v as f32).collect();
            let mut action = vec![0f32; policy.action_len()];
            policy.act(&obs32, &omega, &mut action).unwrap();
            for (j, (&a, &m)) in action.iter().zip(&mean).enumerate() {
                let (lo, hi) = (bounds.low[j], bounds.high[j]);
                let want = match squash {
                    ActionSquash::Clip => (m as f64).clamp(lo, hi),
                    ActionSquash::Tanh => lo + 0.5 * ((m as f64).tanh() + 1.0) * (hi - lo),
                };
                worst = worst.max((a as f64 - want).abs());
            }
        }
        assert!(worst < 1e-4, "{squash:?}: max |action difference| {worst}");
    }
}

/// Same seed and config → the same metrics log, value for value.
#[test]
fn a_seed_reproduces_the_run() {
    let run = |seed| {
        let mut t = trainer("building-9d", seed, Config::preset(Preset::Paper));
        (0..2)
            .map(|_| serde_json::to_value(t.iterate().unwrap()).unwrap())
            .collect::<Vec<_>>()
    };
    let strip = |mut v: Vec<serde_json::Value>| {
        for line in &mut v {
            for timing in [
                "seconds",
                "steps_per_second",
                "rollout_seconds",
                "update_seconds",
            ] {
                line.as_object_mut().unwrap().remove(timing);
            }
        }
        v
    };
    let (a, b, c) = (strip(run(8)), strip(run(8)), strip(run(9)));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// With `lr_anneal` the rate falls linearly with the steps done: the update
/// after 512 of 2048 steps uses 3/4 of it, the one after 1536 a quarter.
#[test]
fn learning_rate_anneals_over_the_run() {
    let mut cfg = Config::preset(Preset::Paper);
    cfg.lr_anneal = true;
    let run = RunSpec {
        env_id: "deep-sea-treasure-v0".into(),
        env_options: EnvOptions::default(),
        total_steps: 2048,
        seed: 1,
    };
    let mut t = Trainer::new(cfg, run).unwrap();
    let mut rates = Vec::new();
    for _ in 0..4 {
        t.iterate().unwrap();
        rates.push(t.learner.lr() / 3e-4);
    }
    for (got, want) in rates.iter().zip([1.0, 0.75, 0.5, 0.25]) {
        assert!((got - want).abs() < 1e-6, "{rates:?}");
    }
}

/// The ablations run: ES, MVS and no diversity on a discrete env.
#[test]
fn every_scalarization_trains_without_diverging() {
    for (sc, div) in [
        (Scalarization::Es, 0.01),
        (Scalarization::Mvs, 0.01),
        (Scalarization::Lsw, 0.0),
    ] {
        let mut cfg = Config::preset(Preset::Paper);
        cfg.scalarization = sc;
        cfg.div_lambda = div;
        let mut t = trainer("fruit-tree-v0", 4, cfg);
        train(&mut t, 2048);
    }
}

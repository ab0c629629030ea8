//! The learner end to end: short seeded runs learn the known fronts, the
//! exported model acts like the trainer's actor, and a seed reproduces a run.

mod common;

use common::{median, per_seed};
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

/// The default configuration for `env` (the `paper` preset's values for it).
fn default_config(env: &str) -> Config {
    Config::for_env(Preset::Paper, env)
}

/// HV of the trainer's current policy: 32 energy ω × 1 episode, paper protocol.
fn hv_32(t: &Trainer) -> f64 {
    t.evaluate(&Protocol::paper(99), 32, 1)
        .unwrap()
        .metrics
        .hv
        .value
}

/// DST (convex map): the discounted (γ = 0.99) true front has HV 360.40 at
/// the env's reference point (0, −25). A policy that only ever takes the
/// nearest treasure scores 0.7 · 24 = 16.8; reaching 90% needs the far,
/// valuable treasures. 20 480 steps (40 updates) of the default
/// configuration, median of 3 seeds; when written, seeds 1–5 all reached
/// the full front.
#[test]
fn deep_sea_treasure_learns_most_of_the_front() {
    let front = pareto_front(DstMap::Convex, 0.99);
    let best = hypervolume(&front, &[0.0, -25.0]).unwrap();
    let hvs = per_seed(&[1, 2, 3], |seed| {
        let mut t = trainer(
            "deep-sea-treasure-v0",
            seed,
            default_config("deep-sea-treasure-v0"),
        );
        train(&mut t, 20_480);
        hv_32(&t)
    });
    assert!(
        median(hvs.clone()) >= 0.9 * best,
        "HV per seed {hvs:?}: median below 90% of the true front's {best}"
    );
}

/// Fruit tree (depth 6, γ = 1): 64 leaves, all Pareto-optimal. A policy that
/// ignored ω would reach one leaf, at best HV 3032.7; the learned front must
/// beat that by 10% (ω changes the leaf reached). A weak bar, stated as it
/// is: when written, seeds 1–5 gave 3437–3699 after 40 960 steps (4–7
/// distinct leaves; the true front's HV is 12 575.87).
#[test]
fn fruit_tree_front_beats_any_single_leaf() {
    let front = d3po_train::env::fruit_tree::pareto_front(6, 1.0).unwrap();
    let reference = [0.0; 6];
    let best = hypervolume(&front, &reference).unwrap();
    let one_leaf = best_single_leaf(&front, &reference);
    let hvs = per_seed(&[1, 2, 3], |seed| {
        let mut t = trainer("fruit-tree-v0", seed, default_config("fruit-tree-v0"));
        train(&mut t, 40_960);
        hv_32(&t)
    });
    let m = median(hvs.clone());
    assert!(
        m >= 1.1 * one_leaf && hvs.iter().all(|&hv| hv <= best * (1.0 + 1e-9)),
        "HV per seed {hvs:?}: best single leaf {one_leaf}, true front {best}"
    );
}

fn best_single_leaf(front: &[[f64; 6]], reference: &[f64]) -> f64 {
    front
        .iter()
        .map(|p| hypervolume(&[*p], reference).unwrap())
        .fold(0.0, f64::max)
}

/// building-9d: the README main job's configuration improves on its
/// untrained ("do nothing") policy, median of 3 seeds, after 245 760 steps
/// (30 updates; the main job runs 10⁶). Evaluation: 16 energy ω × 1 episode,
/// the paper's protocol. When written, seeds 1–5 gave HV ×1.086–1.15 and
/// EU +14 to +27 over the untrained policy; at 10⁶ steps the gain is
/// ×1.4–1.5 (docs/RESULTS.md).
#[test]
fn building_improves_on_the_untrained_policy() {
    let gains = per_seed(&[1, 2, 3], |seed| {
        let mut t = trainer("building-9d", seed, default_config("building-9d"));
        let protocol = Protocol::paper(seed.wrapping_add(1_000_003));
        let before = t.evaluate(&protocol, 16, 1).unwrap().metrics;
        train(&mut t, 245_760);
        let after = t.evaluate(&protocol, 16, 1).unwrap().metrics;
        (after.hv.value / before.hv.value, after.eu - before.eu)
    });
    let hv_ratio = median(gains.iter().map(|g| g.0).collect());
    let eu_gain = median(gains.iter().map(|g| g.1).collect());
    assert!(
        hv_ratio >= 1.05 && eu_gain >= 5.0,
        "per seed (HV ratio, EU gain): {gains:?}"
    );
}

/// Minecart: the untrained policy never brings ore home (HV 198, EU −0.68
/// at the reference point (−1, −1, −200)). After 512 000 steps of the default
/// configuration the median of 3 seeds must at least double the HV and
/// bring EU above 0. When written, seeds 1–5 gave HV 581–674 and EU
/// 0.13–0.18 (at 204 800 steps two of the five had not yet found the ore).
#[test]
fn minecart_learns_to_mine() {
    let results = per_seed(&[1, 2, 3], |seed| {
        let mut t = trainer("minecart-v0", seed, default_config("minecart-v0"));
        let protocol = Protocol::paper(seed.wrapping_add(1_000_003));
        let before = t.evaluate(&protocol, 16, 1).unwrap().metrics;
        train(&mut t, 512_000);
        let after = t.evaluate(&protocol, 16, 1).unwrap().metrics;
        (before.hv.value, after.hv.value, after.eu)
    });
    let ratio = median(results.iter().map(|r| r.1 / r.0).collect());
    let eu = median(results.iter().map(|r| r.2).collect());
    assert!(
        ratio >= 2.0 && eu > 0.0,
        "per seed (HV before, HV after, EU after): {results:?}"
    );
}

/// d3po-infer running the exported file gives the trainer's deterministic
/// action — the mean clipped or tanh-squashed to the bounds, or unchanged
/// for an env that does not clip (building-9d with `clip_actions=false`) —
/// within f32 summation-order and fast-tanh noise. The output layer is
/// scaled up so that some means lie outside the bounds.
#[test]
fn exported_model_acts_like_the_trainer() {
    for (squash, env_clips) in [
        (ActionSquash::Clip, true),
        (ActionSquash::Tanh, true),
        (ActionSquash::Clip, false),
    ] {
        let mut cfg = Config::preset(Preset::Paper);
        cfg.action_squash = squash;
        let run = RunSpec {
            env_id: "building-9d".into(),
            env_options: EnvOptions::new().with("clip_actions", env_clips),
            total_steps: 0,
            seed: 5,
        };
        let mut t = Trainer::new(cfg, run).unwrap();
        train(&mut t, 1024);
        let (w_at, b_at) = t.learner.actor.mlp.layer_offsets(2);
        t.learner.actor.mlp.params_mut()[w_at..b_at]
            .iter_mut()
            .for_each(|p| *p *= 300.0);
        let bytes = t.export().unwrap();
        let mut storage = vec![0f32; bytes.len() / 4];
        let policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage).unwrap();
        let spec = t.spec.clone();
        let ActionSpace::Box(bounds) = &spec.action_space else {
            panic!("building-9d is continuous")
        };
        let (od, d) = (spec.obs_dim(), spec.reward_dim());
        let (mut worst, mut outside) = (0.0f64, 0);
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
                let (lo, hi, m) = (bounds.low[j], bounds.high[j], m as f64);
                outside += (m < lo || m > hi) as usize;
                let want = match (squash, env_clips) {
                    (ActionSquash::Clip, true) => m.clamp(lo, hi),
                    (ActionSquash::Clip, false) => m,
                    (ActionSquash::Tanh, _) => lo + 0.5 * (m.tanh() + 1.0) * (hi - lo),
                };
                // Relative for the unclipped means, which can be large.
                worst = worst.max((a as f64 - want).abs() / want.abs().max(1.0));
            }
        }
        assert!(outside > 0, "{squash:?}: no mean outside the bounds");
        assert!(
            worst < 1e-4,
            "{squash:?}, env clips {env_clips}: max |action difference| {worst}"
        );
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

/// The ablations learn too: ES, MVS and LSW without the diversity term on
/// fruit tree, 40 960 steps, median of 3 seeds, each beyond the best single
/// leaf (ω must change the leaf reached). When written, seeds 1–5 gave
/// 3050–5413 (ES 3609–5413, MVS 3050–4774, no diversity 3510–5134).
#[test]
fn every_ablation_learns_an_omega_dependent_front() {
    let front = d3po_train::env::fruit_tree::pareto_front(6, 1.0).unwrap();
    let one_leaf = best_single_leaf(&front, &[0.0; 6]);
    for (sc, div) in [
        (Scalarization::Es, 0.01),
        (Scalarization::Mvs, 0.01),
        (Scalarization::Lsw, 0.0),
    ] {
        let hvs = per_seed(&[1, 2, 3], |seed| {
            let mut cfg = default_config("fruit-tree-v0");
            cfg.scalarization = sc;
            cfg.div_lambda = div;
            let mut t = trainer("fruit-tree-v0", seed, cfg);
            train(&mut t, 40_960);
            hv_32(&t)
        });
        assert!(
            median(hvs.clone()) > one_leaf,
            "{sc:?}, λ_div {div}: HV per seed {hvs:?} vs best single leaf {one_leaf}"
        );
    }
}

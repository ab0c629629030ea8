//! Time of one D3PO update (GAE + 10 epochs × 32 minibatches, paper preset)
//! on a 512-sample batch of random data, for the Building-9d, Hopper-2d and
//! Humanoid-2d actor/critic shapes.
//!
//! `cargo bench --bench update`

use criterion::{Criterion, criterion_group, criterion_main};
use d3po_train::algo::agent::{Actor, Critic, Head};
use d3po_train::algo::buffer::Rollout;
use d3po_train::algo::rows::Rows;
use d3po_train::algo::{Config, Learner, Preset};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn setup(obs: usize, d: usize, act: usize) -> (Learner, Rollout, Config) {
    let cfg = Config::preset(Preset::Paper);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let input = obs + d;
    let actor = Actor::new(
        input,
        &cfg.hidden,
        Head::Gaussian { dim: act },
        0.0,
        &mut rng,
    )
    .unwrap();
    let critic = Critic::new(input, &cfg.hidden, d, &mut rng).unwrap();
    let mut roll = Rollout::new(cfg.rollout_steps, cfg.num_envs, d, input, act);
    let mut fill = |v: &mut Rows| {
        v.as_mut_slice()
            .iter_mut()
            .for_each(|x| *x = rng.random::<f32>() * 2.0 - 1.0)
    };
    fill(&mut roll.inputs);
    fill(&mut roll.actions);
    fill(&mut roll.logp);
    fill(&mut roll.rewards);
    fill(&mut roll.values);
    fill(&mut roll.next_values);
    roll.omega.as_mut_slice().fill(1.0 / d as f32);
    for x in roll.inputs.iter_mut() {
        x[input - d..].fill(1.0 / d as f32);
    }
    (Learner::new(actor, critic, cfg.lr), roll, cfg)
}

fn update(c: &mut Criterion) {
    let mut group = c.benchmark_group("update-512");
    group.sample_size(20);
    for (name, obs, d, act) in [
        ("building-9d (29+9, 64-64, 23)", 29, 9, 23),
        ("hopper-2d (11+2, 64-64, 3)", 11, 2, 3),
        ("humanoid-2d (348+2, 64-64, 17)", 348, 2, 17),
    ] {
        let (mut learner, mut roll, cfg) = setup(obs, d, act);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        group.bench_function(name, |b| {
            b.iter(|| learner.update(&mut roll, &cfg, &mut rng))
        });
    }
    group.finish();
}

criterion_group!(benches, update);
criterion_main!(benches);

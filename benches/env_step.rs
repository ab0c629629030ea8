//! Step rate of every registered environment: one `step` with a uniformly
//! random valid action, plus the `reset` whenever an episode ends (amortised,
//! as in a rollout). Environments whose `make` fails (e.g. a `building-9d`
//! that is not built yet) are skipped with a note.
//!
//! `cargo bench --bench env_step`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use d3po_train::env::{Action, ActionSpace, EnvOptions, MoEnv, ids, make};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Pre-drawn actions, so the sampler's cost stays out of the measurement.
enum Actions {
    Discrete(Vec<usize>),
    Continuous { dim: usize, values: Vec<f64> },
}

const POOL: usize = 4096;

fn draw(space: &ActionSpace, rng: &mut StdRng) -> Actions {
    match space {
        ActionSpace::Discrete { n } => {
            Actions::Discrete((0..POOL).map(|_| rng.random_range(0..*n)).collect())
        }
        ActionSpace::Box(b) => {
            let mut values = Vec::with_capacity(POOL * b.dim());
            for _ in 0..POOL {
                for (&lo, &hi) in b.low.iter().zip(&b.high) {
                    let (lo, hi) = (lo.max(-1.0), hi.min(1.0));
                    values.push(lo + (hi - lo) * rng.random::<f64>());
                }
            }
            Actions::Continuous {
                dim: b.dim(),
                values,
            }
        }
    }
}

fn bench_env_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    group.throughput(Throughput::Elements(1));
    for id in ids() {
        let mut env: Box<dyn MoEnv> = match make(id, EnvOptions::new()) {
            Ok(env) => env,
            Err(e) => {
                eprintln!("env_step: skipping {id}: {e}");
                continue;
            }
        };
        let spec = env.spec().clone();
        let mut rng = StdRng::seed_from_u64(7);
        let actions = draw(&spec.action_space, &mut rng);
        let mut obs = vec![0.0; spec.obs_dim()];
        let mut reward = vec![0.0; spec.reward_dim()];
        if let Err(e) = env.reset(Some(0), &mut obs) {
            eprintln!("env_step: skipping {id}: reset failed: {e}");
            continue;
        }
        let mut k = 0usize;
        group.bench_function(id, |b| {
            b.iter(|| {
                let action = match &actions {
                    Actions::Discrete(a) => Action::Discrete(a[k % POOL]),
                    Actions::Continuous { dim, values } => {
                        let i = k % POOL;
                        Action::Continuous(&values[i * dim..(i + 1) * dim])
                    }
                };
                k += 1;
                match env.step(action, &mut obs, &mut reward) {
                    Ok(info) if info.done() => {
                        let _ = env.reset(None, &mut obs);
                    }
                    Ok(_) => {}
                    Err(e) => panic!("{id}: step failed: {e}"),
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_env_step);
criterion_main!(benches);

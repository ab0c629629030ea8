//! How far can a controller go on `building-9d`? Model-based reference
//! controllers (not learned), to put the learned fronts next to the physics.
//!
//! Each controller computes the deadbeat action — the HVAC vector that would
//! bring every zone to 20 °C at the next step under the env's own discrete
//! model `T' = A_d T + B_d u`, with the weather the observation shows (one hour
//! old, as the agent sees it) — and applies a fraction `g` of it, smoothed
//! as `a_t = β a_{t−1} + (1 − β) g · deadbeat` (β trades comfort for ramp).
//! `g = 0` is the do-nothing policy (the untrained actor's mean).
//!
//! ```sh
//! cargo run --release -p d3po-train --example building_limits -- [EPISODES] [clip_actions=true|false]
//! ```
//!
//! Prints each controller's undiscounted returns (mean over EPISODES random
//! starts, noise on) and the hypervolume (reference point 0) of the union of
//! all of them, which is what a preference-conditioned policy that could
//! imitate every controller would reach.

use d3po_train::env::building::{Building9d, N_ZONES, OBS_DIM};
use d3po_train::env::{Action, EnvOptions, MoEnv};
use d3po_train::eval::hypervolume;
use d3po_train::eval::pareto::pareto_front;

const N_INPUTS: usize = N_ZONES + 4;
const GROUND: usize = 1;
const OUTDOOR: usize = 2;
const HVAC: usize = 3;
const SOLAR: usize = HVAC + N_ZONES;

/// Solves `m x = rhs` (n × n, row-major) by Gaussian elimination with partial pivoting.
fn solve(mut m: Vec<f64>, mut rhs: Vec<f64>, n: usize) -> Vec<f64> {
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i * n + c].abs().total_cmp(&m[j * n + c].abs()))
            .unwrap_or(c);
        for k in 0..n {
            m.swap(c * n + k, p * n + k);
        }
        rhs.swap(c, p);
        for r in c + 1..n {
            let f = m[r * n + c] / m[c * n + c];
            for k in c..n {
                m[r * n + k] -= f * m[c * n + k];
            }
            rhs[r] -= f * rhs[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| m[r * n + k] * x[k]).sum();
        x[r] = (rhs[r] - s) / m[r * n + r];
    }
    x
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let episodes: usize = args.first().map(|s| s.parse()).transpose()?.unwrap_or(8);
    let clip = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("clip_actions=true");
    let options = EnvOptions::parse(&[clip.to_string()])?;
    let mut env = Building9d::new(options.clone())?;
    let (a_d, b_d) = {
        let (a, b) = env.discrete_matrices();
        (a.to_vec(), b.to_vec())
    };
    let b_hvac: Vec<f64> = (0..N_ZONES)
        .flat_map(|i| (0..N_ZONES).map(move |j| (i, j)))
        .map(|(i, j)| b_d[i * N_INPUTS + HVAC + j])
        .collect();

    let mut points = Vec::new();
    println!("{clip}, {episodes} episodes per controller; returns: comfort×3 energy×3 ramp×3");
    for &beta in &[0.0, 0.5, 0.8] {
        for &g in &[0.0, 0.1, 0.25, 0.5, 0.75, 1.0] {
            let mut total = [0.0; 9];
            for ep in 0..episodes {
                let mut obs = [0.0; OBS_DIM];
                let mut r = [0.0; 9];
                env.reset(Some(1000 + ep as u64), &mut obs)?;
                let mut a = [0.0; N_ZONES];
                loop {
                    let temps: Vec<f64> = obs[..N_ZONES].iter().map(|o| o * 40.0).collect();
                    let t_out = obs[N_ZONES] * 80.0 - 40.0;
                    let ghi = obs[N_ZONES + 1];
                    let t_ground = obs[N_ZONES + 2] * 80.0 - 40.0;
                    let rhs: Vec<f64> = (0..N_ZONES)
                        .map(|i| {
                            let free: f64 = (0..N_ZONES)
                                .map(|j| a_d[i * N_ZONES + j] * temps[j])
                                .sum::<f64>()
                                + b_d[i * N_INPUTS + GROUND] * t_ground
                                + b_d[i * N_INPUTS + OUTDOOR] * t_out
                                + b_d[i * N_INPUTS + SOLAR] * ghi;
                            20.0 - free
                        })
                        .collect();
                    let dead = solve(b_hvac.clone(), rhs, N_ZONES);
                    for (ai, di) in a.iter_mut().zip(&dead) {
                        *ai = beta * *ai + (1.0 - beta) * g * di;
                    }
                    let info = env.step(Action::Continuous(&a), &mut obs, &mut r)?;
                    total.iter_mut().zip(&r).for_each(|(t, x)| *t += x);
                    if info.done() {
                        break;
                    }
                }
            }
            let mean: Vec<f64> = total.iter().map(|t| t / episodes as f64).collect();
            let hv = hypervolume(std::slice::from_ref(&mean), &[0.0; 9])?;
            println!(
                "beta {beta:.1} g {g:.2}: {} | HV {hv:.3e}",
                mean.iter()
                    .map(|v| format!("{v:.0}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            points.push(mean);
        }
    }
    let front = pareto_front(&points)?;
    println!(
        "union of all controllers: {} non-dominated, HV {:.3e}",
        front.len(),
        hypervolume(&front, &[0.0; 9])?
    );
    Ok(())
}

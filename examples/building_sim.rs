//! The building-9d simulation as a process a controller talks to over pipes,
//! so that the C controller (examples/c/hvac_controller.c) and its Rust twin
//! (examples/hvac_controller.rs) run against the real environment.
//!
//! `cargo run --release --example building_sim -- STEPS TICK_MS CONTROLLER [ARGS…]`
//!
//! It starts CONTROLLER with piped stdin/stdout and, every tick, writes one
//! observation line (29 space-separated floats) to it and reads one action
//! line (23 floats) back, then steps the environment. TICK_MS slows the loop
//! to wall-clock pace so a human can publish preferences meanwhile
//! (`d3po-train pref set --service NAME …`). Episode returns go to stderr.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

use d3po_train::env::{Action, EnvOptions, registry};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: building_sim STEPS TICK_MS CONTROLLER [ARGS…]";
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        return Err(usage.into());
    }
    let steps: usize = args[0].parse().map_err(|e| format!("STEPS: {e}"))?;
    let tick = Duration::from_millis(args[1].parse().map_err(|e| format!("TICK_MS: {e}"))?);
    let mut env = registry::make("building-9d", EnvOptions::default())?;
    let (obs_dim, reward_dim) = (env.spec().obs_dim(), env.spec().reward_dim());
    let objectives = env.spec().objectives.clone();

    let mut child = Command::new(&args[2])
        .args(&args[3..])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("starting {}: {e}", args[2]))?;
    let mut to_ctl = child.stdin.take().ok_or("no controller stdin")?;
    let mut from_ctl = BufReader::new(child.stdout.take().ok_or("no controller stdout")?);

    let mut obs = vec![0f64; obs_dim];
    let mut reward = vec![0f64; reward_dim];
    let mut ret = vec![0f64; reward_dim];
    let mut action = Vec::new();
    let mut line = String::new();
    let mut episode = 0u64;
    env.reset(Some(0), &mut obs)?;
    for step in 0..steps {
        let text: Vec<String> = obs.iter().map(|&v| format!("{:e}", v as f32)).collect();
        writeln!(to_ctl, "{}", text.join(" "))?;
        to_ctl.flush()?;
        line.clear();
        if from_ctl.read_line(&mut line)? == 0 {
            return Err(format!("controller exited at step {step}").into());
        }
        action.clear();
        for word in line.split_whitespace() {
            action.push(
                word.parse::<f64>()
                    .map_err(|e| format!("step {step}: `{word}`: {e}"))?,
            );
        }
        let info = env.step(Action::Continuous(&action), &mut obs, &mut reward)?;
        for (r, x) in ret.iter_mut().zip(&reward) {
            *r += x;
        }
        if info.done() {
            report(episode, step + 1, &objectives, &ret);
            ret.iter_mut().for_each(|r| *r = 0.0);
            episode += 1;
            env.reset(Some(episode), &mut obs)?;
        }
        std::thread::sleep(tick);
    }
    report(episode, steps, &objectives, &ret);
    drop(to_ctl); // EOF: the controller exits
    let status = child.wait()?;
    eprintln!("simulated {steps} steps; controller {status}");
    if !status.success() {
        return Err("controller failed".into());
    }
    Ok(())
}

fn report(episode: u64, step: usize, objectives: &[String], ret: &[f64]) {
    let parts: Vec<String> = objectives
        .iter()
        .zip(ret)
        .map(|(n, r)| format!("{n}={r:.2}"))
        .collect();
    eprintln!(
        "episode {episode} (at step {step}) return: {}",
        parts.join(" ")
    );
}

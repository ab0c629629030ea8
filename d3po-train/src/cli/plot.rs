//! `d3po-train plot RUN_DIR…`: learning curves (`curves.svg`) and the final
//! fronts (`front.svg`) of one or more training runs.
//!
//! Runs whose `config.json` agree except for the seed are seeds of one
//! configuration: their curves are drawn as mean ± 1 std. The front plot
//! overlays every run's final front (`eval.json`, or `--report`), the
//! untrained policy's (`eval_initial.json` of the first run, or
//! `--baseline`), the reference point and the env's known front.

use std::path::{Path, PathBuf};

use crate::env::EnvOptions;
use crate::env::registry::{known_front, objective_names};
use crate::eval::policy_eval::EvalReport;
use crate::plot::{FrontPlot, Group, Series, Style, curves_svg, front_plot_svg};
use anyhow::{Context, bail, ensure};
use clap::Args;
use serde_json::Value;

use super::run_dir::write_atomic;

/// Arguments of `plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Run directories (as written by `train --out`).
    #[arg(required = true, value_name = "RUN_DIR")]
    runs: Vec<PathBuf>,
    /// Where to write `curves.svg` and `front.svg` (default: the run
    /// directory when there is one run; required for several).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Legend label of a configuration, repeated once per configuration in
    /// the order they first appear (default: directory names).
    #[arg(long, value_name = "NAME")]
    label: Vec<String>,
    /// Fronts of 4+ objectives as the scatter of every pair instead of
    /// parallel coordinates.
    #[arg(long)]
    pairwise: bool,
    /// The evaluation report in each run directory whose front is plotted
    /// (e.g. `eval_paper.json` written by `eval --out`).
    #[arg(long, value_name = "FILE", default_value = "eval.json")]
    report: String,
    /// The baseline's report, read from the first run directory (the
    /// untrained policy's evaluation under the same protocol; "none" to leave it out).
    #[arg(long, value_name = "FILE", default_value = "eval_initial.json")]
    baseline: String,
    /// File name of the front plot in --out.
    #[arg(long, value_name = "NAME", default_value = "front.svg")]
    front_name: String,
}

/// One run directory, read.
struct Run {
    dir: PathBuf,
    name: String,
    env: String,
    options: EnvOptions,
    /// `config.json` without its seed: equal keys are seeds of one configuration.
    key: Value,
    lines: Vec<Value>,
    report: Option<EvalReport>,
}

fn read_run(dir: &Path, report_name: &str) -> anyhow::Result<Run> {
    let config_path = dir.join("config.json");
    let text = std::fs::read_to_string(&config_path)
        .with_context(|| format!("{}: not a run directory", config_path.display()))?;
    let mut config: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON", config_path.display()))?;
    let env = config
        .get("env")
        .and_then(Value::as_str)
        .with_context(|| format!("{}: no \"env\"", config_path.display()))?
        .to_string();
    let options: Vec<String> = config
        .get("options")
        .and_then(|o| serde_json::from_value(o.clone()).ok())
        .unwrap_or_default();
    let options = EnvOptions::parse(&options)?;
    if let Some(map) = config.as_object_mut() {
        map.remove("seed");
        if let Some(c) = map.get_mut("config").and_then(Value::as_object_mut) {
            c.remove("seed");
        }
    }
    let log_path = dir.join("metrics.jsonl");
    let log = std::fs::read_to_string(&log_path)
        .with_context(|| format!("reading {}", log_path.display()))?;
    // A killed run may end in a partial line: skip what does not parse.
    let lines = log
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .collect();
    let report_path = dir.join(report_name);
    let report = match std::fs::read(&report_path) {
        Ok(b) => Some(
            serde_json::from_slice(&b)
                .with_context(|| format!("{}: not an evaluation report", report_path.display()))?,
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(e).with_context(|| format!("reading {}", report_path.display())),
    };
    Ok(Run {
        dir: dir.to_path_buf(),
        name: dir_name(dir),
        env,
        options,
        key: config,
        lines,
        report,
    })
}

fn dir_name(dir: &Path) -> String {
    let full = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    full.file_name()
        .map_or("run".into(), |n| n.to_string_lossy().into_owned())
}

/// Runs `plot`.
pub fn run(args: PlotArgs) -> anyhow::Result<()> {
    let runs: Vec<Run> = args
        .runs
        .iter()
        .map(|d| read_run(d, &args.report))
        .collect::<anyhow::Result<_>>()?;
    let env = runs[0].env.clone();
    if let Some(other) = runs.iter().find(|r| r.env != env) {
        bail!(
            "{} is a run on {}, {} one on {env}: plot runs of one env together",
            other.dir.display(),
            other.env,
            runs[0].dir.display()
        );
    }
    let out = match (&args.out, runs.len()) {
        (Some(o), _) => o.clone(),
        (None, 1) => runs[0].dir.clone(),
        (None, _) => bail!("several runs: say where the plots go with --out DIR"),
    };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    // Configurations in order of first appearance.
    let mut keys: Vec<&Value> = Vec::new();
    for r in &runs {
        if !keys.contains(&&r.key) {
            keys.push(&r.key);
        }
    }
    ensure!(
        args.label.is_empty() || args.label.len() == keys.len(),
        "--label has {} names for {} configurations",
        args.label.len(),
        keys.len()
    );
    let groups: Vec<Group> = keys
        .iter()
        .enumerate()
        .map(|(i, key)| {
            let members: Vec<&Run> = runs.iter().filter(|r| &&r.key == key).collect();
            let label = args.label.get(i).cloned().unwrap_or_else(|| {
                // Seeds in one parent directory: name the group by the parent.
                let parents: Vec<Option<String>> = members
                    .iter()
                    .map(|r| r.dir.canonicalize().ok()?.parent().map(dir_name))
                    .collect();
                match (&parents[0], members.len()) {
                    (Some(p), n) if n > 1 && parents.iter().all(|q| q == &parents[0]) => p.clone(),
                    _ => members
                        .iter()
                        .map(|r| r.name.clone())
                        .collect::<Vec<_>>()
                        .join(", "),
                }
            });
            Group {
                label,
                runs: members.iter().map(|r| r.lines.clone()).collect(),
            }
        })
        .collect();
    let reward_dim = runs
        .iter()
        .find_map(|r| {
            r.report
                .as_ref()
                .and_then(|rep| rep.front.first().map(Vec::len))
        })
        .or_else(|| {
            runs[0]
                .lines
                .iter()
                .find_map(|l| l.get("episode_return")?.as_array().map(Vec::len))
        })
        .unwrap_or(0);
    let names = objective_names(&env, runs[0].options.clone())
        .filter(|n| n.len() == reward_dim)
        .unwrap_or_else(|| (0..reward_dim).map(|i| format!("objective {i}")).collect());
    let title = if runs.len() == 1 {
        format!("{env} — {}", runs[0].name)
    } else {
        format!(
            "{env} — {}",
            groups
                .iter()
                .map(|g| g.label.as_str())
                .collect::<Vec<_>>()
                .join(" vs ")
        )
    };
    let curves = out.join("curves.svg");
    write_atomic(&curves, curves_svg(&title, &groups, &names).as_bytes())
        .with_context(|| format!("writing {}", curves.display()))?;
    eprintln!("wrote {}", curves.display());

    // Fronts: every run's final evaluation, the untrained policy's once.
    let with_report: Vec<&Run> = runs.iter().filter(|r| r.report.is_some()).collect();
    let Some(first) = with_report.first().and_then(|r| r.report.as_ref()) else {
        eprintln!(
            "no {} in these runs (unfinished?): no front plot",
            args.report
        );
        return Ok(());
    };
    let mut series = Vec::new();
    let initial: Option<EvalReport> = match args.baseline.as_str() {
        "none" => None,
        name => std::fs::read(with_report[0].dir.join(name))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok()),
    };
    if let Some(init) = initial {
        series.push(Series {
            label: "untrained policy".into(),
            points: init.front,
            style: Style::Baseline,
        });
    }
    for r in &with_report {
        if let Some(rep) = &r.report {
            series.push(Series {
                label: r.name.clone(),
                points: rep.front.clone(),
                style: Style::Front,
            });
        }
    }
    let protocol = serde_json::to_value(first.protocol.name)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_else(|| "?".into());
    let plot = FrontPlot {
        title,
        names,
        series,
        reference: Some(first.metrics.ref_point.clone()),
        true_front: known_front(&env, runs[0].options.clone(), first.gamma),
        caption: format!("final fronts, {protocol} protocol, γ = {}", first.gamma),
        pairwise: args.pairwise,
    };
    let front = out.join(&args.front_name);
    write_atomic(&front, front_plot_svg(&plot).as_bytes())
        .with_context(|| format!("writing {}", front.display()))?;
    eprintln!("wrote {}", front.display());
    Ok(())
}

//! `d3po-train metrics --front FILE.csv --ref r1,r2,… [--weights N] …`:
//! every front metric as JSON on stdout.
//!
//! The front is Pareto-filtered first (dominated points and duplicates
//! removed, as morl-baselines does before it reports), unless `--no-filter`.
//! Formats, formulas and sources: docs/METRICS.md. Long computations (the
//! filter and the hypervolume of a large front) report progress on stderr.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::eval::HvMethod;
use crate::eval::front_csv::{CsvFront, parse_front_csv};
use crate::eval::hypervolume::{DEFAULT_SAMPLES, DEFAULT_WORK_BUDGET};
use crate::eval::pareto::pareto_front_reporting;
use crate::eval::summary::{FrontMetrics, front_metrics_reporting};
use crate::eval::utility::{igd, maximum_utility_loss};
use crate::eval::weights::PreferenceSet;
use crate::eval::{HvOptions, HvStrategy};
use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::stderr_progress::StderrProgress;

/// Arguments of `metrics`.
#[derive(Args)]
pub struct MetricsArgs {
    /// CSV file with one point per line (`-` reads stdin); optional header
    /// line of objective names; '#' comments and blank lines are skipped.
    #[arg(long, value_name = "FILE")]
    front: PathBuf,
    /// Hypervolume reference point, one value per objective, comma-separated
    /// (e.g. `--ref 0,-25`).
    #[arg(long = "ref", value_name = "R1,R2,…", allow_hyphen_values = true)]
    ref_point: String,
    /// Size of the EU weight set: the number of weights for `energy` and
    /// `dirichlet`, the divisions per axis for `das-dennis`.
    #[arg(long, value_name = "N", default_value_t = 100)]
    weights: usize,
    /// Which weight set EU averages over. `energy` (Riesz s-energy, "equally
    /// spaced") is what morl-baselines' `equally_spaced_weights` uses.
    #[arg(long, value_enum, default_value_t = WeightKind::Energy)]
    weight_set: WeightKind,
    /// Seed of the weight set (morl-baselines' default is 42).
    #[arg(long, value_name = "S", default_value_t = 42)]
    weight_seed: u64,
    /// Also write a plot of the (filtered) front as SVG; axis names from the
    /// CSV header, else f1, f2, ….
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Title of the plot (default: the CSV's file name).
    #[arg(long, value_name = "TEXT")]
    title: Option<String>,
    /// Use the rows as given instead of Pareto-filtering them first.
    #[arg(long)]
    no_filter: bool,
    /// Hypervolume method: exact, Monte-Carlo, or `auto`: exact for 1-3
    /// objectives; for 4, the exact 4-d sweep unless its deterministic work
    /// counter passes `--hv-budget`; for 5 or more, exact WFG likewise —
    /// Monte-Carlo at once when n(n-1)/2 exceeds the budget for the n
    /// non-dominated points beyond the reference (a certain overrun;
    /// n ≥ 63 247 with the default budget), else after the counter runs out.
    /// The JSON names the method, and for Monte-Carlo its 95% interval.
    #[arg(long, value_enum, default_value_t = HvKind::Auto)]
    hv: HvKind,
    /// Monte-Carlo samples (when the estimate is used).
    #[arg(long, default_value_t = DEFAULT_SAMPLES)]
    hv_samples: u64,
    /// Monte-Carlo seed.
    #[arg(long, default_value_t = 0)]
    hv_seed: u64,
    /// Work budget of `--hv auto` (units of the WFG counter, see docs/METRICS.md).
    #[arg(long, default_value_t = DEFAULT_WORK_BUDGET)]
    hv_budget: u64,
    /// Threads for the exact high-dimensional hypervolume (value unchanged).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Seconds between progress lines on stderr (filter, hypervolume); a
    /// stage that printed also prints its end. 0 prints every report (about
    /// one per percent).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0)]
    progress_every: f64,
    /// A known (true) front, same CSV format: adds IGD and maximum utility loss.
    #[arg(long, value_name = "FILE")]
    known_front: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum WeightKind {
    Energy,
    Dirichlet,
    DasDennis,
}

#[derive(Clone, Copy, ValueEnum)]
enum HvKind {
    Auto,
    Exact,
    MonteCarlo,
}

/// Where the points came from and what the filter did.
#[derive(Serialize)]
struct InputInfo {
    file: String,
    objectives: Option<Vec<String>>,
    points_read: usize,
    pareto_filtered: bool,
    points_removed_by_filter: usize,
}

/// Metrics against a known front.
#[derive(Serialize)]
struct KnownFrontMetrics {
    file: String,
    points: usize,
    igd: f64,
    max_utility_loss: f64,
}

#[derive(Serialize)]
struct Output {
    input: InputInfo,
    #[serde(flatten)]
    metrics: FrontMetrics,
    #[serde(skip_serializing_if = "Option::is_none")]
    known_front: Option<KnownFrontMetrics>,
}

/// Runs `metrics`.
pub fn run(args: MetricsArgs) -> anyhow::Result<()> {
    let ref_point = parse_ref(&args.ref_point)?;
    let progress_every = Duration::try_from_secs_f64(args.progress_every).map_err(|_| {
        anyhow::anyhow!(
            "--progress-every: {} is not a number of seconds ≥ 0",
            args.progress_every
        )
    })?;
    let progress = StderrProgress::new(progress_every);
    let csv = read_front(&args.front)?;
    let dim = csv.dim();
    if csv.points.is_empty() {
        bail!(
            "{}: the front has no points (EU and sparsity are undefined on an empty front)",
            args.front.display()
        );
    }
    if ref_point.len() != dim {
        bail!(
            "the reference point has {} values but the front in {} has {dim} objectives",
            ref_point.len(),
            args.front.display()
        );
    }
    let front = if args.no_filter {
        csv.points.clone()
    } else {
        pareto_front_reporting(&csv.points, &progress)?
    };
    let weights = match args.weight_set {
        WeightKind::Energy => PreferenceSet::Energy {
            count: args.weights,
            seed: args.weight_seed,
        },
        WeightKind::Dirichlet => PreferenceSet::Dirichlet {
            count: args.weights,
            seed: args.weight_seed,
        },
        WeightKind::DasDennis => PreferenceSet::DasDennis {
            partitions: args.weights,
        },
    };
    let hv = HvOptions {
        strategy: match args.hv {
            HvKind::Auto => HvStrategy::Auto {
                work_budget: args.hv_budget,
            },
            HvKind::Exact => HvStrategy::Exact,
            HvKind::MonteCarlo => HvStrategy::MonteCarlo,
        },
        samples: args.hv_samples,
        seed: args.hv_seed,
        threads: args.threads,
        // The front below comes from the filter, unless --no-filter.
        non_dominated: !args.no_filter,
    };
    let metrics = front_metrics_reporting(&front, &ref_point, weights, &hv, &progress)
        .context("computing metrics")?;
    estimate_notice("metrics", &metrics.hv);
    if let Some(plot) = &args.plot {
        let names = csv
            .header
            .clone()
            .unwrap_or_else(|| (1..=dim).map(|i| format!("f{i}")).collect());
        // The file name, not the path: plots get committed and shared.
        let title = args.title.clone().unwrap_or_else(|| {
            args.front
                .file_name()
                .map_or("front".into(), |f| f.to_string_lossy().into_owned())
        });
        let known = match &args.known_front {
            Some(path) => Some(read_front(path)?.points),
            None => None,
        };
        let picture = crate::plot::FrontPlot {
            title,
            names,
            series: vec![crate::plot::Series {
                label: if args.no_filter {
                    "front (unfiltered)"
                } else {
                    "front"
                }
                .into(),
                points: front.clone(),
                style: crate::plot::Style::Front,
            }],
            reference: Some(ref_point.clone()),
            true_front: known,
            caption: String::new(),
            pairwise: false,
        };
        std::fs::write(plot, crate::plot::front_plot_svg(&picture))
            .with_context(|| format!("writing {}", plot.display()))?;
    }
    let known_front = match &args.known_front {
        Some(path) => Some(known_front_metrics(path, &front, &weights, dim)?),
        None => None,
    };
    let out = Output {
        input: InputInfo {
            file: args.front.display().to_string(),
            objectives: csv.header,
            points_read: csv.points.len(),
            pareto_filtered: !args.no_filter,
            points_removed_by_filter: csv.points.len() - front.len(),
        },
        metrics,
        known_front,
    };
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// One stderr line when a hypervolume is a Monte-Carlo estimate, with its
/// reason and 95% interval. Also in the JSON; said here so an estimate is
/// never taken for the exact value by someone reading only the terminal.
pub(crate) fn estimate_notice(verb: &str, hv: &crate::eval::HvResult) {
    if let HvMethod::MonteCarlo {
        ci95,
        samples,
        reason,
        ..
    } = &hv.method
    {
        eprintln!(
            "{verb}: hypervolume is a Monte-Carlo estimate ({reason}): {:e}, \
             95% interval [{:e}, {:e}] from {samples} samples",
            hv.value, ci95[0], ci95[1]
        );
    }
}

fn known_front_metrics(
    path: &Path,
    front: &[Vec<f64>],
    weights: &PreferenceSet,
    dim: usize,
) -> anyhow::Result<KnownFrontMetrics> {
    let known = read_front(path)?;
    if known.points.is_empty() {
        bail!("{}: the known front has no points", path.display());
    }
    if known.dim() != dim {
        bail!(
            "the known front in {} has {} objectives, the front has {dim}",
            path.display(),
            known.dim()
        );
    }
    let w = weights.generate(dim)?;
    Ok(KnownFrontMetrics {
        file: path.display().to_string(),
        points: known.points.len(),
        igd: igd(&known.points, front)?,
        max_utility_loss: maximum_utility_loss(front, &known.points, &w)?,
    })
}

/// Parses `r1,r2,…` into finite numbers.
fn parse_ref(text: &str) -> anyhow::Result<Vec<f64>> {
    let mut out = Vec::new();
    for (i, field) in text.split(',').enumerate() {
        let field = field.trim();
        let value: f64 = field.parse().map_err(|_| {
            anyhow::anyhow!(
                "--ref: value {} ('{field}') is not a number; expected comma-separated numbers like 0,-25",
                i + 1
            )
        })?;
        if !value.is_finite() {
            bail!("--ref: value {} is NaN or infinite", i + 1);
        }
        out.push(value);
    }
    Ok(out)
}

fn read_front(path: &Path) -> anyhow::Result<CsvFront> {
    let mut text = String::new();
    if path == Path::new("-") {
        std::io::stdin()
            .read_to_string(&mut text)
            .context("reading the front from stdin (is it UTF-8 text?)")?;
    } else {
        text = std::fs::read_to_string(path)
            .with_context(|| format!("reading {} (must be a UTF-8 CSV file)", path.display()))?;
    }
    parse_front_csv(&text).with_context(|| format!("{}: not a valid front CSV", path.display()))
}

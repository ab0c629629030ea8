//! Plots as standalone SVG files (open in any browser, diff in git): front
//! plots ([`front`]) and learning curves ([`curves`]), drawn into panels
//! with real axes ([`panel`], [`scale`]) by a small SVG writer ([`svg`]).
//!
//! Why our own writer and not `plotters`: the pictures here are few and
//! fixed — a scatter, pair scatters, parallel coordinates on a shared scale,
//! small multiples of curves with bands — and what makes them readable is
//! layout we would write on top of any library anyway: tick sets chosen so
//! labels do not touch, rotated axis names, legends that wrap, captions
//! stating the normalisation. `plotters` has no parallel-coordinates chart
//! and does not keep labels apart; its SVG backend would add a dependency
//! tree for the part (lines, circles, text) that is a few lines here. The
//! browser test (`tests/browser/plots.test.mjs`) measures the real text
//! boxes of every kind of plot and checks that none overlap.

pub mod curves;
pub mod front;
mod panel;
pub mod scale;
mod svg;

pub use curves::{Group, curves_svg};
pub use front::{FrontPlot, Series, Style, front_plot_svg};

/// The front of an evaluation report, titled with the env and `run` (a run
/// or model name), with the report's reference point, the env's known front
/// (native envs that have one) and a baseline (e.g. the untrained policy's
/// report) when given.
pub fn report_svg(
    report: &crate::eval::policy_eval::EvalReport,
    names: &[String],
    run: &str,
    options: &crate::env::EnvOptions,
    baseline: Option<&crate::eval::policy_eval::EvalReport>,
) -> String {
    let protocol = serde_json::to_value(report.protocol.name)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_else(|| "?".into());
    let mut series = vec![Series {
        label: "trained policy".into(),
        points: report.front.clone(),
        style: Style::Front,
    }];
    if let Some(b) = baseline {
        series.insert(
            0,
            Series {
                label: "untrained policy".into(),
                points: b.front.clone(),
                style: Style::Baseline,
            },
        );
    }
    front_plot_svg(&FrontPlot {
        title: format!("{} — {run}", report.env_id),
        names: names.to_vec(),
        series,
        reference: Some(report.metrics.ref_point.clone()),
        true_front: crate::env::registry::known_front(
            &report.env_id,
            options.clone(),
            report.gamma,
        ),
        caption: format!("{protocol} protocol, γ = {}", report.gamma),
        pairwise: false,
    })
}

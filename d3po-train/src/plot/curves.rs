//! Learning curves from `metrics.jsonl` logs: evaluation HV and EU, the
//! training return of each objective, approx KL, clip fraction, policy std
//! and throughput, one small panel each. Runs that are seeds of one
//! configuration form a group, drawn as the mean with a ±1 std band across
//! its seeds (at the steps every seed logged); other runs are lines of their
//! own, with a legend. Curves longer than [`MAX_POINTS`] are averaged over
//! bins of consecutive updates.

use serde_json::Value;

use super::panel::{Axes, Panel};
use super::scale::Scale;
use super::svg::{Anchor, FONT, PALETTE, Rect, Svg, TextStyle, text_width};

/// Runs plotted as one line (one run, or the seeds of one configuration).
#[derive(Clone, Debug)]
pub struct Group {
    pub label: String,
    /// Each run's log lines, as written to `metrics.jsonl`.
    pub runs: Vec<Vec<Value>>,
}

/// Reads one metric's value from a log line (`None`: not logged there).
type Reader = Box<dyn Fn(&Value) -> Option<f64>>;

/// What one panel plots: its title and how to read a value from a line.
struct Metric {
    title: String,
    read: Reader,
}

fn field(key: &'static str) -> Reader {
    Box::new(move |line| {
        line.get(key)
            .and_then(Value::as_f64)
            .filter(|v| v.is_finite())
    })
}

fn metrics(objectives: &[String]) -> Vec<Metric> {
    let mut m = vec![
        Metric {
            title: "evaluation HV".into(),
            read: field("eval_hv"),
        },
        Metric {
            title: "evaluation EU".into(),
            read: field("eval_eu"),
        },
    ];
    for (i, name) in objectives.iter().enumerate() {
        m.push(Metric {
            title: format!("training return: {name}"),
            read: Box::new(move |line| {
                line.get("episode_return")
                    .and_then(|r| r.get(i))
                    .and_then(Value::as_f64)
                    .filter(|v| v.is_finite())
            }),
        });
    }
    m.extend([
        Metric {
            title: "approx KL".into(),
            read: field("approx_kl"),
        },
        Metric {
            title: "clip fraction".into(),
            read: field("clip_fraction"),
        },
        Metric {
            title: "policy std (mean)".into(),
            read: field("mean_std"),
        },
        Metric {
            title: "steps/s".into(),
            read: field("steps_per_second"),
        },
    ]);
    m
}

/// One curve: x (steps) and the mean, with the std across seeds.
struct Curve {
    x: Vec<f64>,
    mean: Vec<f64>,
    std: Vec<f64>,
}

/// The group's curve of `metric`: at each step every run logged a value
/// for, the mean and (population) std across the runs.
fn curve(group: &Group, metric: &Metric) -> Curve {
    let per_run: Vec<std::collections::BTreeMap<u64, f64>> = group
        .runs
        .iter()
        .map(|lines| {
            lines
                .iter()
                .filter_map(|l| Some((l.get("steps")?.as_u64()?, (metric.read)(l)?)))
                .collect()
        })
        .collect();
    let mut c = Curve {
        x: vec![],
        mean: vec![],
        std: vec![],
    };
    let Some(first) = per_run.first() else {
        return c;
    };
    for &step in first.keys() {
        let values: Vec<f64> = per_run
            .iter()
            .filter_map(|r| r.get(&step).copied())
            .collect();
        if values.len() != per_run.len() {
            continue;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        c.x.push(step as f64);
        c.mean.push(mean);
        c.std.push(var.sqrt());
    }
    c
}

/// Most points a drawn curve keeps: longer ones are averaged over bins of
/// consecutive logged steps (a 5 M-step run logs thousands of updates; a
/// panel is ~300 px wide, so more points only make the file heavier).
pub const MAX_POINTS: usize = 300;

/// `c` averaged over bins of `ceil(len / MAX_POINTS)` consecutive points.
fn thin(c: Curve) -> Curve {
    let k = c.x.len().div_ceil(MAX_POINTS).max(1);
    if k == 1 {
        return c;
    }
    let mean = |v: &[f64]| {
        v.chunks(k)
            .map(|b| b.iter().sum::<f64>() / b.len() as f64)
            .collect()
    };
    Curve {
        x: mean(&c.x),
        mean: mean(&c.mean),
        std: mean(&c.std),
    }
}

/// The SVG of the learning curves of `groups` (`objectives` name the
/// return panels; `title` names the env and runs).
pub fn curves_svg(title: &str, groups: &[Group], objectives: &[String]) -> String {
    let metrics = metrics(objectives);
    let cols = 3;
    let (cw, ch) = (340.0, 240.0);
    let width = cols as f64 * cw + 20.0;
    // Legend: one row per group, with its seed count.
    let legend: Vec<String> = groups
        .iter()
        .map(|g| {
            if g.runs.len() > 1 {
                format!("{} (mean ± 1 std of {} seeds)", g.label, g.runs.len())
            } else {
                g.label.clone()
            }
        })
        .collect();
    let mut rows: Vec<Vec<usize>> = vec![];
    let mut used = f64::INFINITY;
    for (i, l) in legend.iter().enumerate() {
        let w = 30.0 + text_width(l, FONT) + 20.0;
        if used + w > width - 40.0 {
            rows.push(vec![]);
            used = 0.0;
        }
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
        used += w;
    }
    let header = 36.0 + 20.0 * rows.len() as f64;
    let panels = metrics.len();
    let height = header + ch * panels.div_ceil(cols) as f64 + 10.0;
    let mut svg = Svg::new(width, height);
    svg.text(
        (width / 2.0, 22.0),
        &super::panel::fit_text(title, width - 20.0),
        TextStyle::LABEL.size(15.0).anchor(Anchor::Middle).bold(),
    );
    for (r, row) in rows.iter().enumerate() {
        let y = 40.0 + 20.0 * r as f64;
        let mut x = 20.0;
        for &i in row {
            let color = PALETTE[i % PALETTE.len()];
            svg.line((x, y - 4.0), (x + 20.0, y - 4.0), color, 2.5);
            let b = svg.text((x + 26.0, y), &legend[i], TextStyle::LABEL);
            x = b.right() + 20.0;
        }
    }
    for (k, metric) in metrics.iter().enumerate() {
        let outer = Rect {
            x: 10.0 + (k % cols) as f64 * cw,
            y: header + (k / cols) as f64 * ch,
            w: cw,
            h: ch,
        };
        let curves: Vec<Curve> = groups.iter().map(|g| thin(curve(g, metric))).collect();
        let xs = curves.iter().flat_map(|c| c.x.iter().copied());
        let ys = curves
            .iter()
            .flat_map(|c| c.mean.iter().zip(&c.std).flat_map(|(m, s)| [m - s, m + s]));
        let x = Scale::fit(xs, 0.0, 1.0);
        let y = Scale::fit(ys, 0.0, 1.0);
        let panel = Panel::draw(
            &mut svg,
            outer,
            x,
            y,
            &Axes {
                title: &metric.title,
                x_label: "environment steps",
                y_label: "",
            },
        );
        if curves.iter().all(|c| c.x.is_empty()) {
            svg.text(
                (
                    panel.area.x + panel.area.w / 2.0,
                    panel.area.y + panel.area.h / 2.0,
                ),
                "not logged",
                TextStyle::LABEL.anchor(Anchor::Middle).color("#888"),
            );
        }
        for (i, c) in curves.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let at = |v: &[f64]| -> Vec<(f64, f64)> {
                c.x.iter().zip(v).map(|(&x, &y)| panel.at(x, y)).collect()
            };
            if groups[i].runs.len() > 1 {
                let up: Vec<f64> = c.mean.iter().zip(&c.std).map(|(m, s)| m + s).collect();
                let down: Vec<f64> = c.mean.iter().zip(&c.std).map(|(m, s)| m - s).collect();
                svg.band(&at(&up), &at(&down), color);
            }
            let points = at(&c.mean);
            if points.len() == 1 {
                svg.marker(points[0], super::svg::Marker::Dot, color);
            }
            svg.polyline(&points, color, 1.6, 1.0);
        }
    }
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn run(offset: f64) -> Vec<Value> {
        (1..=4)
            .map(|u| {
                json!({
                    "update": u, "steps": u * 100, "approx_kl": 0.01 * u as f64 + offset,
                    "episode_return": [u as f64, null], "eval_hv": if u % 2 == 0 { json!(u as f64) } else { json!(null) },
                })
            })
            .collect()
    }

    #[test]
    fn seeds_of_one_configuration_give_their_mean_and_std() {
        let g = Group {
            label: "cfg".into(),
            runs: vec![run(0.0), run(0.02)],
        };
        let m = metrics(&["a".into(), "b".into()]);
        let kl = m.iter().find(|m| m.title == "approx KL").unwrap();
        let c = curve(&g, kl);
        assert_eq!(c.x, [100.0, 200.0, 300.0, 400.0]);
        // Values 0.01 and 0.03 at step 100: mean 0.02, std 0.01.
        assert!((c.mean[0] - 0.02).abs() < 1e-12 && (c.std[0] - 0.01).abs() < 1e-12);
        // Evaluations only where logged; a null return is no point.
        let hv = curve(&g, &m[0]);
        assert_eq!(hv.x, [200.0, 400.0]);
        let ret_b = m.iter().find(|m| m.title == "training return: b").unwrap();
        assert!(curve(&g, ret_b).x.is_empty());
    }

    #[test]
    fn long_curves_are_averaged_over_bins() {
        let n = 3 * MAX_POINTS + 1;
        let c = Curve {
            x: (0..n).map(|i| i as f64).collect(),
            mean: vec![2.0; n],
            std: vec![0.5; n],
        };
        let t = thin(c);
        // Bins of 4: ceil(901 / 4) = 226 points, the first at x = 1.5.
        assert_eq!(t.x.len(), n.div_ceil(4));
        assert_eq!(t.x[0], 1.5);
        assert!(t.mean.iter().all(|&m| m == 2.0) && t.std.iter().all(|&s| s == 0.5));
    }

    #[test]
    fn one_panel_per_metric_and_a_band_only_for_groups() {
        let groups = [
            Group {
                label: "two seeds".into(),
                runs: vec![run(0.0), run(0.02)],
            },
            Group {
                label: "one run".into(),
                runs: vec![run(0.1)],
            },
        ];
        let svg = curves_svg("env", &groups, &["a".into(), "b".into()]);
        // 2 + 2 returns + 4 = 8 panels, each with a frame drawn twice
        // (under and over the grid).
        assert_eq!(svg.matches(r##"fill="none" stroke="#999""##).count(), 16);
        // Bands: the group's, in every panel where it has data (hv, return a, kl).
        assert_eq!(svg.matches("fill-opacity=\"0.2\"").count(), 3);
        assert!(svg.contains("mean ± 1 std of 2 seeds") && svg.contains("not logged"));
    }
}

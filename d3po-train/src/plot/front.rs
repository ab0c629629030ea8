//! Front plots: one or more fronts (seeds, or trained vs untrained) with the
//! reference point and, where the env knows it, the true front.
//!
//! - 2 objectives: a scatter with ticks and grid;
//! - 3 objectives (or `pairwise`): the scatter of every pair of objectives
//!   (an oblique 3-d projection hides depth; pairs do not);
//! - 4 or more: parallel coordinates on one shared scale, each axis as the
//!   fraction of the way from the reference point to the best value any
//!   plotted front reaches on it (stated in the caption), so the height of a
//!   line says how much of the attainable range a policy gets on that
//!   objective and axes can be compared.

use super::panel::{Axes, Panel, fit_text};
use super::scale::{Scale, short};
use super::svg::{Anchor, FONT, Marker, PALETTE, Rect, Svg, TextStyle, text_width};

/// How a front is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Filled markers / solid lines (a trained policy's front).
    Front,
    /// Hollow markers / dashed grey lines (a baseline, e.g. the untrained policy).
    Baseline,
}

/// One front with its legend label.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<Vec<f64>>,
    pub style: Style,
}

/// Everything a front plot shows.
#[derive(Clone, Debug, Default)]
pub struct FrontPlot {
    /// The env id and run name (never a file path of the machine).
    pub title: String,
    /// Objective names (one per coordinate).
    pub names: Vec<String>,
    pub series: Vec<Series>,
    /// The hypervolume reference point, if known.
    pub reference: Option<Vec<f64>>,
    /// The env's true Pareto front, if known.
    pub true_front: Option<Vec<Vec<f64>>>,
    /// A line of context under the plot (protocol, γ, …).
    pub caption: String,
    /// Scatter of every pair of objectives instead of parallel coordinates.
    pub pairwise: bool,
}

const GREY: &str = "#7f7f7f";
const TRUE_COLOR: &str = "#222";
const REF_COLOR: &str = "#d62728";

fn color(plot: &FrontPlot, i: usize) -> &'static str {
    match plot.series[i].style {
        Style::Baseline => GREY,
        Style::Front => {
            // Fronts take the palette in order, skipping grey.
            let k = plot.series[..i]
                .iter()
                .filter(|s| s.style == Style::Front)
                .count();
            let usable: Vec<&str> = PALETTE.iter().copied().filter(|c| *c != GREY).collect();
            usable[k % usable.len()]
        }
    }
}

/// The SVG of `plot`.
pub fn front_plot_svg(plot: &FrontPlot) -> String {
    let d = plot.names.len();
    let points = plot.series.iter().map(|s| s.points.len()).sum::<usize>();
    let parallel = d >= 4 && !plot.pairwise;
    let pairs: Vec<(usize, usize)> = match d {
        0 | 1 => vec![],
        2 => vec![(0, 1)],
        _ => (0..d).flat_map(|j| (0..j).map(move |i| (i, j))).collect(),
    };
    // Panel sizes: one large panel for 2-d, a row for 3-d, a lower-triangle
    // matrix for more.
    let (cols, cell) = match d {
        2 => (1, (640.0, 440.0)),
        3 => (3, (330.0, 310.0)),
        _ if parallel => (1, (0.0, 0.0)),
        _ => (d - 1, (170.0, 150.0)),
    };
    let width = if parallel {
        (110.0 * d as f64 + 120.0).max(760.0)
    } else {
        (cols as f64 * cell.0 + 20.0).max(480.0)
    };
    let legend = legend_items(plot);
    let legend_rows = legend_layout(&legend, width - 40.0);
    let header = 34.0 + 20.0 * legend_rows.len() as f64;
    let body = if parallel {
        parallel_height(&plot.names, width)
    } else if d == 3 {
        cell.1
    } else {
        cell.1 * (cols as f64)
    };
    let height = header + body + 62.0;
    let mut svg = Svg::new(width, height);
    svg.text(
        (width / 2.0, 22.0),
        &fit_text(&plot.title, width - 20.0),
        TextStyle::LABEL.size(15.0).anchor(Anchor::Middle).bold(),
    );
    draw_legend(&mut svg, &legend, &legend_rows, 34.0);
    let mut notes = Vec::new();
    if points == 0 || d < 2 {
        svg.text(
            (width / 2.0, header + body / 2.0),
            if d < 2 {
                "a front needs 2 or more objectives"
            } else {
                "empty front"
            },
            TextStyle::LABEL.anchor(Anchor::Middle),
        );
    } else if parallel {
        parallel_coordinates(
            &mut svg,
            plot,
            Rect {
                x: 0.0,
                y: header,
                w: width,
                h: body,
            },
            &mut notes,
        );
    } else {
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let (col, row) = if d == 3 { (k, 0) } else { (i, j - 1) };
            let outer = Rect {
                x: 10.0 + col as f64 * cell.0,
                y: header + row as f64 * cell.1,
                w: cell.0,
                h: cell.1,
            };
            scatter(&mut svg, plot, outer, (i, j), &mut notes);
        }
    }
    notes.dedup();
    let mut caption = plot.caption.clone();
    for n in notes {
        if !caption.is_empty() {
            caption.push_str("; ");
        }
        caption.push_str(&n);
    }
    let per = plot
        .series
        .iter()
        .map(|s| s.points.len().to_string())
        .collect::<Vec<_>>()
        .join(" / ");
    let caption = if caption.is_empty() {
        format!("points: {per}")
    } else {
        format!("points: {per}; {caption}")
    };
    // The caption may be long: split it over two lines where needed.
    let lines = wrap(&caption, width - 20.0, 3);
    for (k, line) in lines.iter().enumerate() {
        svg.text(
            (10.0, height - 42.0 + 16.0 * k as f64),
            line,
            TextStyle::LABEL.color("#555"),
        );
    }
    svg.finish()
}

struct LegendItem {
    label: String,
    marker: Marker,
    color: &'static str,
}

fn legend_items(plot: &FrontPlot) -> Vec<LegendItem> {
    let mut items: Vec<LegendItem> = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendItem {
            label: s.label.clone(),
            marker: if s.style == Style::Front {
                Marker::Dot
            } else {
                Marker::Ring
            },
            color: color(plot, i),
        })
        .collect();
    if plot.true_front.as_ref().is_some_and(|f| !f.is_empty()) {
        items.push(LegendItem {
            label: "known front".into(),
            marker: Marker::Cross,
            color: TRUE_COLOR,
        });
    }
    if plot.reference.is_some() && plot.names.len() < 4 || plot.reference.is_some() && plot.pairwise
    {
        items.push(LegendItem {
            label: "reference point".into(),
            marker: Marker::Cross,
            color: REF_COLOR,
        });
    }
    items
}

/// Rows of legend item indices that fit `width`.
fn legend_layout(items: &[LegendItem], width: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = f64::INFINITY;
    for (i, item) in items.iter().enumerate() {
        let w = 18.0 + text_width(&item.label, FONT) + 18.0;
        if used + w > width {
            rows.push(Vec::new());
            used = 0.0;
        }
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
        used += w;
    }
    rows
}

fn draw_legend(svg: &mut Svg, items: &[LegendItem], rows: &[Vec<usize>], top: f64) {
    for (r, row) in rows.iter().enumerate() {
        let y = top + 14.0 + 20.0 * r as f64;
        let mut x = 20.0;
        for &i in row {
            let item = &items[i];
            svg.marker((x + 5.0, y - 4.0), item.marker, item.color);
            let label = fit_text(&item.label, 400.0);
            let bx = svg.text((x + 16.0, y), &label, TextStyle::LABEL);
            x = bx.right() + 18.0;
        }
    }
}

/// Splits `text` at spaces into at most `max_lines` lines of `width` px
/// (the last one cut with an ellipsis).
fn wrap(text: &str, width: f64, max_lines: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![String::new()];
    for word in text.split(' ') {
        let count = lines.len();
        let Some(last) = lines.last_mut() else { break };
        let candidate = if last.is_empty() {
            word.to_string()
        } else {
            format!("{last} {word}")
        };
        if text_width(&candidate, FONT) <= width || last.is_empty() {
            *last = candidate;
        } else if count < max_lines {
            lines.push(word.to_string());
        } else {
            *last = fit_text(&candidate, width);
            break;
        }
    }
    lines.iter().map(|l| fit_text(l, width * 1.1)).collect()
}

/// One pair of objectives as a scatter.
fn scatter(
    svg: &mut Svg,
    plot: &FrontPlot,
    outer: Rect,
    (i, j): (usize, usize),
    notes: &mut Vec<String>,
) {
    let data = || plot.series.iter().flat_map(|s| s.points.iter());
    let truth = plot.true_front.iter().flatten();
    let xs: Vec<f64> = data()
        .map(|p| p[i])
        .chain(truth.clone().map(|p| p[i]))
        .collect();
    let ys: Vec<f64> = data().map(|p| p[j]).chain(truth.map(|p| p[j])).collect();
    // The reference point joins the ranges when it is near the data (within
    // one data span); a far one would squash the front into a corner.
    let (mut xr, mut yr) = (xs.clone(), ys.clone());
    let mut reference = None;
    if let Some(r) = &plot.reference {
        let near = |v: &[f64], c: f64| {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let span = (hi - lo).max(1e-12 * lo.abs().max(1.0));
            c >= lo - span && c <= hi + span
        };
        if near(&xs, r[i]) && near(&ys, r[j]) {
            xr.push(r[i]);
            yr.push(r[j]);
            reference = Some((r[i], r[j]));
        } else {
            notes.push(format!(
                "reference point ({}) outside the plotted range",
                r.iter().map(|v| short(*v)).collect::<Vec<_>>().join(", ")
            ));
        }
    }
    let x = Scale::fit(xr, 0.0, 1.0);
    let y = Scale::fit(yr, 0.0, 1.0);
    // Panels have no title of their own: the picture's title is above them
    // and pair panels are named by their axes.
    let panel = Panel::draw(
        svg,
        outer,
        x,
        y,
        &Axes {
            title: "",
            x_label: &plot.names[i],
            y_label: &plot.names[j],
        },
    );
    if let Some((rx, ry)) = reference {
        svg.marker(panel.at(rx, ry), Marker::Cross, REF_COLOR);
    }
    let known: Vec<(f64, f64)> = plot
        .true_front
        .iter()
        .flatten()
        .map(|p| panel.at(p[i], p[j]))
        .collect();
    svg.markers(&known, Marker::Cross, TRUE_COLOR);
    // Baselines first, so the trained fronts are drawn over them.
    let mut order: Vec<usize> = (0..plot.series.len()).collect();
    order.sort_by_key(|&k| plot.series[k].style == Style::Front);
    for k in order {
        let s = &plot.series[k];
        let marker = if s.style == Style::Front {
            Marker::Dot
        } else {
            Marker::Ring
        };
        let at: Vec<(f64, f64)> = s.points.iter().map(|p| panel.at(p[i], p[j])).collect();
        svg.markers(&at, marker, color(plot, k));
    }
}

/// Height of the parallel axes (px).
const PARALLEL_PLOT: f64 = 300.0;

/// Where the first and last parallel axes stand.
fn parallel_span(left: f64, right: f64) -> (f64, f64) {
    (left + 80.0, right - 40.0)
}

/// Height of the parallel-coordinates body: the axes plus room for their
/// names below, rotated when they do not fit side by side.
fn parallel_height(names: &[String], width: f64) -> f64 {
    let (l, r) = parallel_span(0.0, width);
    let step = (r - l) / (names.len().max(2) - 1) as f64;
    let widest = names
        .iter()
        .map(|n| text_width(&fit_text(n, 100.0), FONT))
        .fold(0.0, f64::max);
    let room = if widest + 8.0 > step {
        widest * 0.65 + 30.0
    } else {
        34.0
    };
    40.0 + PARALLEL_PLOT + room
}

/// Parallel coordinates on the shared reference-to-ideal scale.
fn parallel_coordinates(svg: &mut Svg, plot: &FrontPlot, outer: Rect, notes: &mut Vec<String>) {
    let d = plot.names.len();
    let all = || {
        plot.series
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(plot.true_front.iter().flatten())
    };
    let ideal: Vec<f64> = (0..d)
        .map(|j| all().map(|p| p[j]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    let floor: Vec<f64> = match &plot.reference {
        Some(r) => r.clone(),
        None => (0..d)
            .map(|j| all().map(|p| p[j]).fold(f64::INFINITY, f64::min))
            .collect(),
    };
    let unit = |p: &[f64], j: usize| {
        let span = ideal[j] - floor[j];
        if span > 0.0 {
            (p[j] - floor[j]) / span
        } else {
            1.0
        }
    };
    let lowest = all()
        .flat_map(|p| (0..d).map(move |j| (p, j)))
        .map(|(p, j)| unit(p, j))
        .fold(1.0, f64::min);
    let lo = ((lowest * 10.0).floor() / 10.0).min(0.9);
    let top = outer.y + 40.0;
    let bottom = top + PARALLEL_PLOT;
    let (left, right) = parallel_span(outer.x, outer.right());
    let step = (right - left) / (d - 1) as f64;
    let y = Scale::exact(lo, 1.0, bottom, top);
    // The shared scale on the left, with a grid across.
    for (v, l) in y.ticks(5) {
        let py = y.at(v);
        svg.line((left, py), (right, py), "#e4e4e4", 1.0);
        svg.text(
            (left - 8.0, py + 4.0),
            &l,
            TextStyle::LABEL.color("#444").anchor(Anchor::End),
        );
    }
    svg.text(
        (outer.x + 22.0, (top + bottom) / 2.0),
        if plot.reference.is_some() {
            "fraction of reference → ideal"
        } else {
            "fraction of worst → ideal"
        },
        TextStyle::LABEL.anchor(Anchor::Middle).angle(-90.0),
    );
    // Axis names below, rotated when they would touch; ideal values on top.
    let widest = plot
        .names
        .iter()
        .map(|n| text_width(&fit_text(n, 100.0), FONT))
        .fold(0.0, f64::max);
    let rotate = widest + 8.0 > step;
    let ideal_labels: Vec<String> = ideal.iter().map(|v| short(*v)).collect();
    let ideal_rotate = ideal_labels
        .iter()
        .map(|l| text_width(l, FONT))
        .fold(0.0, f64::max)
        + 8.0
        > step;
    for (j, (name, ideal_label)) in plot.names.iter().zip(&ideal_labels).enumerate() {
        let x = left + j as f64 * step;
        svg.line((x, top), (x, bottom), "#555", 1.0);
        let name = fit_text(name, 100.0);
        if rotate {
            svg.text(
                (x + 4.0, bottom + 16.0),
                &name,
                TextStyle::LABEL.anchor(Anchor::End).angle(-40.0),
            );
        } else {
            svg.text(
                (x, bottom + 18.0),
                &name,
                TextStyle::LABEL.anchor(Anchor::Middle),
            );
        }
        let style = TextStyle::LABEL.color("#444");
        if ideal_rotate {
            svg.text((x - 2.0, top - 12.0), ideal_label, style.angle(-40.0));
        } else {
            svg.text((x, top - 12.0), ideal_label, style.anchor(Anchor::Middle));
        }
    }
    let line = |p: &[f64]| -> Vec<(f64, f64)> {
        (0..d)
            .map(|j| (left + j as f64 * step, y.at(unit(p, j).clamp(lo, 1.0))))
            .collect()
    };
    for p in plot.true_front.iter().flatten() {
        svg.polyline(&line(p), TRUE_COLOR, 1.0, 0.6);
    }
    let mut order: Vec<usize> = (0..plot.series.len()).collect();
    order.sort_by_key(|&k| plot.series[k].style == Style::Front);
    for k in order {
        let s = &plot.series[k];
        for p in &s.points {
            svg.polyline(
                &line(p),
                color(plot, k),
                1.2,
                if s.style == Style::Front { 0.55 } else { 0.4 },
            );
        }
    }
    notes.push(format!(
        "each axis: (value − {}) / (ideal − {}), ideal = the best value any plotted front reaches (printed above the axis)",
        if plot.reference.is_some() { "reference" } else { "worst" },
        if plot.reference.is_some() { "reference" } else { "worst" },
    ));
    if let Some(r) = &plot.reference {
        notes.push(if r.iter().all(|v| *v == r[0]) {
            format!("reference point {} on every axis", short(r[0]))
        } else {
            format!(
                "reference point ({})",
                r.iter().map(|v| short(*v)).collect::<Vec<_>>().join(", ")
            )
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The words of every text in `svg`, in order (captions may wrap).
    fn words(svg: &str) -> String {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The numbers after `key="` in `svg`, in order.
    fn attrs(svg: &str, key: &str) -> Vec<f64> {
        svg.split(&format!(" {key}=\""))
            .skip(1)
            .filter_map(|t| t.split('"').next()?.parse().ok())
            .collect()
    }

    fn plot(d: usize, n: usize) -> FrontPlot {
        FrontPlot {
            title: "env — run".into(),
            names: (0..d).map(|i| format!("objective_{i}")).collect(),
            series: vec![
                Series {
                    label: "seed 0".into(),
                    points: (0..n)
                        .map(|k| (0..d).map(|j| (k * (j + 1)) as f64).collect())
                        .collect(),
                    style: Style::Front,
                },
                Series {
                    label: "untrained".into(),
                    points: vec![vec![0.5; d]],
                    style: Style::Baseline,
                },
            ],
            reference: Some(vec![-1.0; d]),
            true_front: None,
            caption: "paper protocol".into(),
            pairwise: false,
        }
    }

    #[test]
    fn every_point_is_drawn_once_per_panel() {
        // 2-d: one panel; 3-d: three pair panels.
        let svg = front_plot_svg(&plot(2, 5));
        assert_eq!(
            svg.matches("<circle").count(),
            5 + 1 + 2,
            "5 dots, 1 ring, 2 legend"
        );
        let svg = front_plot_svg(&plot(3, 5));
        assert_eq!(svg.matches("<circle").count(), 3 * 6 + 2);
        // 9-d: one polyline per point; pairwise: 36 panels.
        let svg = front_plot_svg(&plot(9, 5));
        assert_eq!(svg.matches("<polyline").count(), 6);
        let mut p = plot(4, 5);
        p.pairwise = true;
        assert_eq!(front_plot_svg(&p).matches("<circle").count(), 6 * 6 + 2);
    }

    #[test]
    fn the_reference_point_sits_on_its_coordinates() {
        // Front (0,0)…(4,8) and reference (−1,−1): the cross is inside the
        // panel, left of and below every dot.
        let svg = front_plot_svg(&plot(2, 5));
        // Cross markers in the reference colour: the legend's, then the plot's.
        let crosses: Vec<(f64, f64)> = svg
            .split("<path d=\"M")
            .skip(1)
            .filter(|t| {
                t.split('>')
                    .next()
                    .is_some_and(|tag| tag.contains(REF_COLOR))
            })
            .filter_map(|t| {
                let (x, y) = t.split_once('l')?.0.split_once(',')?;
                Some((x.parse::<f64>().ok()? + 4.0, y.parse::<f64>().ok()? + 4.0))
            })
            .collect();
        assert_eq!(crosses.len(), 2, "legend and plot");
        let (x, y) = crosses[1];
        let body = &svg[svg.find("<g fill=").expect("dots")..];
        let (cx, cy) = (attrs(body, "cx"), attrs(body, "cy"));
        assert!(cx.len() >= 5);
        assert!(
            cx.iter().all(|&c| c > x) && cy.iter().all(|&c| c < y),
            "{x},{y} {cx:?} {cy:?}"
        );
        let mut far = plot(2, 5);
        far.reference = Some(vec![-1000.0, -1000.0]);
        let svg = front_plot_svg(&far);
        assert!(words(&svg).contains("reference point (-1000, -1000) outside the plotted range"));
    }

    #[test]
    fn parallel_axes_share_the_stated_normalisation() {
        let mut p = plot(4, 1);
        // One front point (0,0,0,0) plus the baseline at 0.5: ideal 0.5 on
        // every axis, so the baseline lies at 1.0 (the top) everywhere.
        p.series[0].points = vec![vec![0.0; 4]];
        let svg = front_plot_svg(&p);
        let text = words(&svg);
        assert!(text.contains("fraction of reference → ideal"));
        assert!(
            text.contains("(value − reference) / (ideal − reference)"),
            "{text}"
        );
        assert!(text.contains("points: 1 / 1"));
        // The front point is at (0 − (−1)) / (0.5 − (−1)) = 2/3 on each axis.
        // Shown range: [floor(10 · 2/3) / 10, 1] = [0.6, 1] over the 300 px
        // between y = 94 (header 54 + 40) and 394, so y = 394 − 300 · (2/3 −
        // 0.6) / 0.4 = 344; the first axis stands at x = 80.
        assert!(svg.contains(r#"points="80.0,344.0 "#), "{svg}");
    }

    #[test]
    fn empty_fronts_and_one_objective_say_so() {
        let mut p = plot(2, 0);
        p.series.truncate(1);
        assert!(front_plot_svg(&p).contains("empty front"));
        assert!(front_plot_svg(&plot(1, 3)).contains("2 or more objectives"));
    }
}

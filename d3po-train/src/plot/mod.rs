//! Front plots as standalone SVG (no plotting dependency, opens in any
//! browser): a scatter for 2 objectives, an oblique 3-d projection with
//! axes for 3, parallel coordinates for more.

use std::fmt::Write;

const W: f64 = 640.0;
const H: f64 = 480.0;
const M: f64 = 60.0;

/// SVG of `front` (points of `names.len()` objectives, maximised). `title`
/// goes on top. Empty fronts give a plot that says so.
pub fn front_svg(front: &[Vec<f64>], names: &[String], title: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    let _ = write!(
        s,
        r#"<text x="{}" y="20" text-anchor="middle" font-size="14">{}</text>"#,
        W / 2.0,
        escape(title)
    );
    let d = names.len();
    if front.is_empty() || d == 0 {
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">empty front</text></svg>"#,
            W / 2.0,
            H / 2.0
        );
        return s;
    }
    let (lo, hi): (Vec<f64>, Vec<f64>) = (0..d)
        .map(|j| {
            let (a, b) = front
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[j]), b.max(p[j]))
                });
            if b > a { (a, b) } else { (a - 0.5, b + 0.5) }
        })
        .unzip();
    let unit = |p: &[f64], j: usize| (p[j] - lo[j]) / (hi[j] - lo[j]);
    match d {
        1 | 2 => {
            let (x0, y0, x1, y1) = (M, H - M, W - M, M);
            axis(&mut s, (x0, y0), (x1, y0), &names[0], lo[0], hi[0]);
            if d == 2 {
                axis(&mut s, (x0, y0), (x0, y1), &names[1], lo[1], hi[1]);
            }
            for p in front {
                let x = x0 + unit(p, 0) * (x1 - x0);
                let y = if d == 2 {
                    y0 + unit(p, 1) * (y1 - y0)
                } else {
                    y0
                };
                let _ = write!(
                    s,
                    r##"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="#1f77b4"/>"##
                );
            }
        }
        3 => {
            // Oblique projection: x right, y up, z receding up-right.
            let o = (M + 40.0, H - M);
            let (ax, ay, az) = (
                (W - 2.0 * M - 120.0, 0.0),
                (0.0, -(H - 2.0 * M - 120.0)),
                (120.0, -100.0),
            );
            let at = |u: f64, v: f64, w: f64| {
                (
                    o.0 + u * ax.0 + v * ay.0 + w * az.0,
                    o.1 + u * ax.1 + v * ay.1 + w * az.1,
                )
            };
            for (j, end) in [at(1.0, 0.0, 0.0), at(0.0, 1.0, 0.0), at(0.0, 0.0, 1.0)]
                .into_iter()
                .enumerate()
            {
                axis(&mut s, o, end, &names[j], lo[j], hi[j]);
            }
            for p in front {
                let (fx, fy) = at(unit(p, 0), 0.0, unit(p, 2));
                let (x, y) = at(unit(p, 0), unit(p, 1), unit(p, 2));
                let _ = write!(
                    s,
                    r##"<line x1="{fx:.1}" y1="{fy:.1}" x2="{x:.1}" y2="{y:.1}" stroke="#bbb"/><circle cx="{x:.1}" cy="{y:.1}" r="4" fill="#1f77b4"/>"##
                );
            }
        }
        _ => {
            // Parallel coordinates, each axis scaled to its own range.
            let step = (W - 2.0 * M) / (d - 1) as f64;
            for j in 0..d {
                let x = M + j as f64 * step;
                axis(&mut s, (x, H - M), (x, M), &names[j], lo[j], hi[j]);
            }
            for p in front {
                let pts: Vec<String> = (0..d)
                    .map(|j| {
                        format!(
                            "{:.1},{:.1}",
                            M + j as f64 * step,
                            H - M - unit(p, j) * (H - 2.0 * M)
                        )
                    })
                    .collect();
                let _ = write!(
                    s,
                    r##"<polyline points="{}" fill="none" stroke="#1f77b4" stroke-opacity="0.5"/>"##,
                    pts.join(" ")
                );
            }
        }
    }
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" text-anchor="end" fill="#666">{} points</text></svg>"##,
        W - 10.0,
        H - 10.0,
        front.len()
    );
    s
}

/// A labelled axis from `a` to `b` with its range at both ends.
fn axis(s: &mut String, a: (f64, f64), b: (f64, f64), name: &str, lo: f64, hi: f64) {
    let _ = write!(
        s,
        r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="black"/>"#,
        a.0, a.1, b.0, b.1
    );
    let _ = write!(
        s,
        r##"<text x="{:.1}" y="{:.1}" fill="#666">{}</text>"##,
        a.0 + 3.0,
        a.1 + 14.0,
        short(lo)
    );
    let _ = write!(
        s,
        r##"<text x="{:.1}" y="{:.1}" fill="#666">{}</text>"##,
        b.0 + 3.0,
        b.1 - 4.0,
        short(hi)
    );
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-weight="bold">{}</text>"#,
        b.0 + 3.0,
        b.1 - 18.0,
        escape(name)
    );
}

fn short(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        format!("{v:.3}")
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// [`front_svg`] of an evaluation report's front, titled with the env, the
/// front size, the protocol and γ.
pub fn report_svg(report: &crate::eval::policy_eval::EvalReport, names: &[String]) -> String {
    let protocol = serde_json::to_value(report.protocol.name)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_else(|| "?".into());
    let title = format!(
        "{} — {} front, {protocol} protocol, γ = {}",
        report.env_id,
        report.front.len(),
        report.gamma
    );
    front_svg(&report.front, names, &title)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(d: usize) -> Vec<String> {
        (0..d).map(|i| format!("obj<{i}>")).collect()
    }

    #[test]
    fn one_mark_per_point_for_every_dimension() {
        let front: Vec<Vec<f64>> = (0..7)
            .map(|i| (0..9).map(|j| (i * j) as f64).collect())
            .collect();
        for d in [2usize, 3] {
            let f: Vec<Vec<f64>> = front.iter().map(|p| p[..d].to_vec()).collect();
            let svg = front_svg(&f, &names(d), "t");
            assert_eq!(svg.matches("<circle").count(), 7, "d = {d}");
            assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        }
        let svg = front_svg(&front, &names(9), "t");
        assert_eq!(svg.matches("<polyline").count(), 7);
        assert!(svg.contains("obj&lt;8&gt;"), "names are escaped");
        // The extreme point of a 2-d front sits at the right end of the x axis.
        let svg = front_svg(&[vec![0.0, 1.0], vec![1.0, 0.0]], &names(2), "t");
        assert!(svg.contains(&format!(r#"cx="{:.1}" cy="{:.1}""#, W - M, H - M)));
    }

    #[test]
    fn empty_and_constant_fronts_do_not_divide_by_zero() {
        assert!(front_svg(&[], &names(2), "t").contains("empty front"));
        let svg = front_svg(&[vec![1.0, 1.0]], &names(2), "t");
        assert!(!svg.contains("NaN"));
    }
}

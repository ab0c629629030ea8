//! One x–y chart inside a larger picture: frame, grid, ticks chosen so
//! their labels fit, axis titles and a panel title. Fronts and learning
//! curves both draw into panels.

use super::scale::Scale;
use super::svg::{Anchor, FONT, Rect, Svg, TextStyle, text_width};

/// A panel: its outer box and the scales of its plotting area.
pub struct Panel {
    pub x: Scale,
    pub y: Scale,
    pub area: Rect,
}

/// What a panel shows on its axes.
pub struct Axes<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
}

/// Room for the y tick labels: the widest label of a trial tick set.
fn y_label_room(lo: f64, hi: f64) -> f64 {
    let trial = Scale::exact(lo, hi, 0.0, 1.0);
    trial
        .ticks(5)
        .iter()
        .map(|(_, l)| text_width(l, FONT))
        .fold(0.0, f64::max)
}

impl Panel {
    /// Lays out a panel in `outer` for data ranges `x` and `y` (as from
    /// [`Scale::fit`]; their pixel ends are replaced) and draws its axes.
    pub fn draw(svg: &mut Svg, outer: Rect, x: Scale, y: Scale, axes: &Axes) -> Panel {
        let left = outer.x + 22.0 + y_label_room(y.lo, y.hi) + 6.0;
        let top = outer.y + 22.0;
        let area = Rect {
            x: left,
            y: top,
            w: (outer.right() - 10.0 - left).max(10.0),
            h: (outer.bottom() - 40.0 - top).max(10.0),
        };
        let x = Scale::exact(x.lo, x.hi, area.x, area.right());
        let y = Scale::exact(y.lo, y.hi, area.bottom(), area.y);
        svg.rect(area, "none", "#999");
        let style = TextStyle::LABEL.color("#444");
        // x ticks: the most that keep neighbouring labels 8 px apart.
        let x_ticks = (2..=8)
            .rev()
            .map(|n| x.ticks(n))
            .find(|t| {
                t.windows(2).all(|w| {
                    let gap = x.at(w[1].0) - x.at(w[0].0);
                    gap >= (text_width(&w[0].1, FONT) + text_width(&w[1].1, FONT)) / 2.0 + 8.0
                })
            })
            .unwrap_or_default();
        for (v, l) in &x_ticks {
            let px = x.at(*v);
            svg.line((px, area.y), (px, area.bottom()), "#e4e4e4", 1.0);
            // A label that would stick out of the panel (into the next one,
            // or the picture's edge) keeps its grid line only.
            let half = text_width(l, FONT) / 2.0;
            if px - half >= outer.x && px + half <= outer.right() {
                svg.text((px, area.bottom() + 14.0), l, style.anchor(Anchor::Middle));
            }
        }
        // y ticks: labels at least 1.6 lines apart.
        let y_ticks = (2..=6)
            .rev()
            .map(|n| y.ticks(n))
            .find(|t| {
                t.windows(2)
                    .all(|w| y.at(w[0].0) - y.at(w[1].0) >= 1.6 * FONT)
            })
            .unwrap_or_default();
        for (v, l) in &y_ticks {
            let py = y.at(*v);
            svg.line((area.x, py), (area.right(), py), "#e4e4e4", 1.0);
            // Near the bottom corner a y label would meet the first x label.
            if py <= area.bottom() - 0.6 * FONT {
                svg.text((area.x - 5.0, py + 4.0), l, style.anchor(Anchor::End));
            }
        }
        svg.rect(area, "none", "#999");
        let label = TextStyle::LABEL;
        let fit = |text: &str, room: f64| fit_text(text, room);
        svg.text(
            (area.x + area.w / 2.0, area.bottom() + 31.0),
            &fit(axes.x_label, area.w),
            label.anchor(Anchor::Middle),
        );
        let (cx, cy) = (outer.x + 14.0, area.y + area.h / 2.0);
        svg.text(
            (cx, cy),
            &fit(axes.y_label, area.h),
            label.anchor(Anchor::Middle).angle(-90.0),
        );
        svg.text(
            (area.x + area.w / 2.0, outer.y + 15.0),
            &fit(axes.title, outer.w - 10.0),
            label.anchor(Anchor::Middle).bold(),
        );
        Panel { x, y, area }
    }

    /// Pixel position of a data point.
    pub fn at(&self, x: f64, y: f64) -> (f64, f64) {
        (self.x.at(x), self.y.at(y))
    }
}

/// `text` shortened with an ellipsis to fit `room` px at the label size
/// (bold titles are a little wider, hence the margin).
pub fn fit_text(text: &str, room: f64) -> String {
    if text_width(text, FONT) * 1.1 <= room {
        return text.to_string();
    }
    let mut out: String = String::new();
    for c in text.chars() {
        out.push(c);
        if text_width(&out, FONT) * 1.1 + text_width("…", FONT) > room {
            out.pop();
            break;
        }
    }
    out.push('…');
    out
}

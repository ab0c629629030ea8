//! A small SVG document writer: the shapes the plots use, text with an
//! estimate of its extent (so layouts can keep labels apart without a font
//! library), and escaping.

use std::fmt::Write;

/// Font size of ordinary labels (px); titles are larger.
pub const FONT: f64 = 12.0;

/// An axis-aligned box: left, top, width, height (px).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    pub fn right(&self) -> f64 {
        self.x + self.w
    }
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }
}

/// Width of `text` at `size` px in a sans-serif font, erring wide: the
/// average advance of DejaVu/Liberation Sans is ~0.55 em for digits and
/// lower case and ~0.7 em for capitals, so 0.62 em per character (0.72 for
/// capitals) bounds the usual labels. The browser test measures the real
/// boxes and checks none overlap.
pub fn text_width(text: &str, size: f64) -> f64 {
    text.chars()
        .map(|c| {
            if c.is_uppercase() || c == 'm' || c == 'w' {
                0.78
            } else {
                0.62
            }
        })
        .sum::<f64>()
        * size
}

/// Horizontal anchor of a text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

impl Anchor {
    fn name(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// The document being written.
pub struct Svg {
    out: String,
}

impl Svg {
    pub fn new(width: f64, height: f64) -> Self {
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="DejaVu Sans, Liberation Sans, Arial, sans-serif" font-size="{FONT}"><rect width="100%" height="100%" fill="white"/>"#
        );
        Svg { out }
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.out.push_str("</svg>");
        self.out
    }

    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), stroke: &str, width: f64) {
        let _ = write!(
            self.out,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{stroke}" stroke-width="{width}"/>"#,
            a.0, a.1, b.0, b.1
        );
    }

    pub fn rect(&mut self, r: Rect, fill: &str, stroke: &str) {
        let _ = write!(
            self.out,
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}" stroke="{stroke}"/>"#,
            r.x, r.y, r.w, r.h
        );
    }

    /// A point marker: filled circle, hollow circle, or a cross.
    pub fn marker(&mut self, at: (f64, f64), style: Marker, color: &str) {
        let (x, y) = at;
        let _ = match style {
            Marker::Dot => write!(
                self.out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="3.5" fill="{color}" fill-opacity="0.85"/>"#
            ),
            Marker::Ring => write!(
                self.out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="none" stroke="{color}" stroke-width="1.5"/>"#
            ),
            Marker::Cross => write!(
                self.out,
                r#"<path d="M{:.1},{:.1}l8,8m0,-8l-8,8" stroke="{color}" stroke-width="2"/>"#,
                x - 4.0,
                y - 4.0
            ),
        };
    }

    /// Many markers of one style and colour, as one group (fronts can have
    /// thousands of points: the shared attributes are written once).
    pub fn markers(&mut self, points: &[(f64, f64)], style: Marker, color: &str) {
        if points.is_empty() {
            return;
        }
        let _ = match style {
            Marker::Dot => write!(self.out, r#"<g fill="{color}" fill-opacity="0.85">"#),
            Marker::Ring => write!(
                self.out,
                r#"<g fill="none" stroke="{color}" stroke-width="1.5">"#
            ),
            Marker::Cross => write!(self.out, r#"<g stroke="{color}" stroke-width="2">"#),
        };
        for &(x, y) in points {
            let _ = match style {
                Marker::Dot => write!(self.out, r#"<circle cx="{x:.1}" cy="{y:.1}" r="3.5"/>"#),
                Marker::Ring => write!(self.out, r#"<circle cx="{x:.1}" cy="{y:.1}" r="4"/>"#),
                Marker::Cross => write!(
                    self.out,
                    r#"<path d="M{:.1},{:.1}l8,8m0,-8l-8,8"/>"#,
                    x - 4.0,
                    y - 4.0
                ),
            };
        }
        self.out.push_str("</g>");
    }

    pub fn polyline(&mut self, points: &[(f64, f64)], stroke: &str, width: f64, opacity: f64) {
        if points.is_empty() {
            return;
        }
        let mut d = String::new();
        for (x, y) in points {
            let _ = write!(d, "{x:.1},{y:.1} ");
        }
        let _ = write!(
            self.out,
            r#"<polyline points="{}" fill="none" stroke="{stroke}" stroke-width="{width}" stroke-opacity="{opacity}"/>"#,
            d.trim_end()
        );
    }

    /// A filled band between `upper` and `lower` (same x, left to right).
    pub fn band(&mut self, upper: &[(f64, f64)], lower: &[(f64, f64)], fill: &str) {
        if upper.is_empty() {
            return;
        }
        let mut d = String::new();
        for (i, (x, y)) in upper.iter().chain(lower.iter().rev()).enumerate() {
            let _ = write!(d, "{}{x:.1},{y:.1}", if i == 0 { "M" } else { "L" });
        }
        let _ = write!(
            self.out,
            r#"<path d="{d}Z" fill="{fill}" fill-opacity="0.2" stroke="none"/>"#
        );
    }

    /// Text at `at` (baseline), optionally rotated about that point by
    /// `angle` degrees. Returns its estimated box.
    pub fn text(&mut self, at: (f64, f64), text: &str, style: TextStyle) -> Rect {
        let size = style.size;
        let w = text_width(text, size);
        let (x, y) = at;
        let weight = if style.bold {
            r#" font-weight="bold""#
        } else {
            ""
        };
        let rotate = if style.angle != 0.0 {
            format!(r#" transform="rotate({} {x:.1} {y:.1})""#, style.angle)
        } else {
            String::new()
        };
        let _ = write!(
            self.out,
            r#"<text x="{x:.1}" y="{y:.1}" text-anchor="{}" font-size="{size}" fill="{}"{weight}{rotate}>{}</text>"#,
            style.anchor.name(),
            style.color,
            escape(text)
        );
        let left = match style.anchor {
            Anchor::Start => x,
            Anchor::Middle => x - w / 2.0,
            Anchor::End => x - w,
        };
        Rect {
            x: left,
            y: y - size,
            w,
            h: size * 1.25,
        }
    }
}

/// Point marker shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Marker {
    Dot,
    Ring,
    Cross,
}

/// How a text is drawn.
#[derive(Clone, Copy, Debug)]
pub struct TextStyle {
    pub size: f64,
    pub anchor: Anchor,
    pub bold: bool,
    pub color: &'static str,
    /// Rotation in degrees (negative: counter-clockwise, reading upwards).
    pub angle: f64,
}

impl TextStyle {
    pub const LABEL: TextStyle = TextStyle {
        size: FONT,
        anchor: Anchor::Start,
        bold: false,
        color: "#222",
        angle: 0.0,
    };
    pub fn anchor(self, anchor: Anchor) -> Self {
        TextStyle { anchor, ..self }
    }
    pub fn size(self, size: f64) -> Self {
        TextStyle { size, ..self }
    }
    pub fn bold(self) -> Self {
        TextStyle { bold: true, ..self }
    }
    pub fn color(self, color: &'static str) -> Self {
        TextStyle { color, ..self }
    }
    pub fn angle(self, angle: f64) -> Self {
        TextStyle { angle, ..self }
    }
}

/// Colours of series, in order (Tableau 10, readable on white).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Escapes the characters XML gives meaning to.
pub fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_its_box_follows_the_anchor() {
        let mut s = Svg::new(100.0, 100.0);
        let r = s.text((50.0, 20.0), "a<b", TextStyle::LABEL.anchor(Anchor::End));
        assert!((r.right() - 50.0).abs() < 1e-9 && r.w > 0.0);
        let doc = s.finish();
        assert!(doc.contains("a&lt;b") && doc.ends_with("</svg>"));
    }
}

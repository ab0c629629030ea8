//! Reading a front from CSV text (the input of `d3po-train metrics`).
//!
//! Format (also in docs/METRICS.md):
//! * one point per line, its objective values separated by commas
//!   (spaces around a value are ignored); every row has the same number of
//!   values;
//! * blank lines and lines whose first non-blank character is `#` are skipped;
//! * an optional header: the first remaining line is a header when *none* of
//!   its fields parses as a number and none is empty (e.g. `treasure,time`). A first line with
//!   some numbers and some words is an error, not a header, so a typo in the
//!   first point is never silently dropped;
//! * values are decimal floats as Rust parses them (`1`, `-0.5`, `2e-3`);
//!   `NaN` and `inf` parse but are rejected, as are empty fields.
//!
//! * a UTF-8 byte-order mark at the start (what spreadsheet programs write)
//!   is dropped.
//!
//! Every error names the 1-based line, so a bad file is easy to fix.

use std::fmt;

/// A front read from CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvFront {
    /// Objective names from the header, if there was one.
    pub header: Option<Vec<String>>,
    /// The points, in file order.
    pub points: Vec<Vec<f64>>,
}

impl CsvFront {
    /// Number of objectives (0 for an empty front without a header).
    pub fn dim(&self) -> usize {
        match (&self.header, self.points.first()) {
            (_, Some(p)) => p.len(),
            (Some(h), None) => h.len(),
            (None, None) => 0,
        }
    }
}

/// Why a CSV front could not be read.
#[derive(Clone, Debug, PartialEq)]
pub enum CsvError {
    /// A field that is not a number (or is empty).
    NotANumber {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The field as written.
        field: String,
    },
    /// NaN or ±inf.
    NonFinite {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A row whose length differs from the first row's (or the header's).
    Ragged {
        /// 1-based line.
        line: usize,
        /// Values expected.
        expected: usize,
        /// Values found.
        found: usize,
    },
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CsvError::NotANumber {
                line,
                column,
                field,
            } => write!(f, "line {line}, column {column}: '{field}' is not a number"),
            CsvError::NonFinite { line, column } => write!(
                f,
                "line {line}, column {column}: NaN or infinite values are not allowed in a front"
            ),
            CsvError::Ragged {
                line,
                expected,
                found,
            } => write!(
                f,
                "line {line} has {found} values, expected {expected} like the first row"
            ),
        }
    }
}

impl std::error::Error for CsvError {}

/// Parses CSV text into a front (see the module docs for the format). An
/// input with no data rows gives an empty front; callers that need points
/// decide whether that is an error.
pub fn parse_front_csv(text: &str) -> Result<CsvFront, CsvError> {
    let mut header: Option<Vec<String>> = None;
    let mut points: Vec<Vec<f64>> = Vec::new();
    let mut width: Option<usize> = None;
    let mut first = true;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        if std::mem::take(&mut first)
            && fields
                .iter()
                .all(|f| !f.is_empty() && f.parse::<f64>().is_err())
        {
            width = Some(fields.len());
            header = Some(fields.iter().map(|f| f.to_string()).collect());
            continue;
        }
        let expected = *width.get_or_insert(fields.len());
        if fields.len() != expected {
            return Err(CsvError::Ragged {
                line,
                expected,
                found: fields.len(),
            });
        }
        let mut point = Vec::with_capacity(fields.len());
        for (c, field) in fields.iter().enumerate() {
            let column = c + 1;
            let value: f64 = field.parse().map_err(|_| CsvError::NotANumber {
                line,
                column,
                field: field.to_string(),
            })?;
            if !value.is_finite() {
                return Err(CsvError::NonFinite { line, column });
            }
            point.push(value);
        }
        points.push(point);
    }
    Ok(CsvFront { header, points })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_comments_blank_lines_and_spaces() {
        let text = "# a comment\n\ntreasure, time\n 0.7 , -1\n8.2,-3\n\n# end\n";
        let front = parse_front_csv(text).unwrap();
        assert_eq!(
            front.header,
            Some(vec!["treasure".to_string(), "time".to_string()])
        );
        assert_eq!(front.points, vec![vec![0.7, -1.0], vec![8.2, -3.0]]);
        assert_eq!(front.dim(), 2);
    }

    #[test]
    fn a_byte_order_mark_is_dropped() {
        // Issue 17: "'\u{feff}1' is not a number".
        let front = parse_front_csv("\u{feff}1,2\n2,1\n").unwrap();
        assert_eq!(front.points, vec![vec![1.0, 2.0], vec![2.0, 1.0]]);
        let named = parse_front_csv("\u{feff}treasure,time\n1,2\n").unwrap();
        assert_eq!(named.header, Some(vec!["treasure".into(), "time".into()]));
        // Only at the very start: elsewhere it is a stray character.
        assert!(parse_front_csv("1,2\n\u{feff}2,1\n").is_err());
    }

    #[test]
    fn no_header_and_exponents() {
        let front = parse_front_csv("1e1,2\r\n3,-4.5e-1\r\n").unwrap();
        assert_eq!(front.header, None);
        assert_eq!(front.points, vec![vec![10.0, 2.0], vec![3.0, -0.45]]);
    }

    #[test]
    fn a_half_numeric_first_line_is_an_error_not_a_header() {
        assert_eq!(
            parse_front_csv("1.0,abc\n2,3\n"),
            Err(CsvError::NotANumber {
                line: 1,
                column: 2,
                field: "abc".into()
            })
        );
    }

    #[test]
    fn ragged_rows_name_their_line() {
        assert_eq!(
            parse_front_csv("a,b\n1,2\n\n3\n"),
            Err(CsvError::Ragged {
                line: 4,
                expected: 2,
                found: 1
            })
        );
        // The header fixes the width too.
        assert_eq!(
            parse_front_csv("a,b,c\n1,2\n"),
            Err(CsvError::Ragged {
                line: 2,
                expected: 3,
                found: 2
            })
        );
    }

    #[test]
    fn nan_inf_and_empty_fields_are_rejected() {
        assert_eq!(
            parse_front_csv("1,2\n3,NaN\n"),
            Err(CsvError::NonFinite { line: 2, column: 2 })
        );
        assert_eq!(
            parse_front_csv("-inf,2\n"),
            Err(CsvError::NonFinite { line: 1, column: 1 })
        );
        assert!(matches!(
            parse_front_csv("1,,2\n"),
            Err(CsvError::NotANumber {
                line: 1,
                column: 2,
                ..
            })
        ));
    }

    #[test]
    fn nothing_but_a_header_is_an_empty_front() {
        let front = parse_front_csv("x,y\n").unwrap();
        assert!(front.points.is_empty());
        assert_eq!(front.dim(), 2);
        assert_eq!(parse_front_csv("").unwrap().dim(), 0);
    }
}

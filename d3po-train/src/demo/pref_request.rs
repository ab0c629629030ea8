//! The body of `POST /api/pref`, checked before anything is published, and
//! the simplex renormalisation behind the sliders.
//!
//! Two forms:
//! * `{"weights": [w0, …, w(m-1)]}` — a full ω: m JSON numbers in [0, 1], not
//!   all zero; normalised to sum 1.
//! * `{"index": i, "value": v}` — one slider moved to v ∈ [0, 1]; the others
//!   are rescaled to share 1 − v in their current proportions (see
//!   [`move_slider`]).
//!
//! The renormalisation is done here, on the server, not in the page: the
//! server is the one place that knows the ω in force, so two pages moving
//! sliders at once stay consistent and the page holds no logic to test.

use serde_json::Value;

/// A request, checked: what to do with the current ω.
#[derive(Clone, Debug, PartialEq)]
pub enum PrefRequest {
    /// Replace ω (already normalised to sum 1).
    Weights(Vec<f64>),
    /// Move slider `index` to `value` and renormalise the others.
    Slider {
        /// Objective index.
        index: usize,
        /// New weight in [0, 1].
        value: f64,
    },
}

/// Parses and checks a request body for an env with `m` objectives. The
/// error is the message of the 400 response.
pub fn parse(body: &[u8], m: usize) -> Result<PrefRequest, String> {
    let v: Value =
        serde_json::from_slice(body).map_err(|e| format!("the body is not valid JSON: {e}"))?;
    let Value::Object(map) = v else {
        return Err(
            "expected a JSON object {\"weights\": […]} or {\"index\": i, \"value\": v}".into(),
        );
    };
    if let Some(known) = map
        .keys()
        .find(|k| !matches!(k.as_str(), "weights" | "index" | "value"))
    {
        return Err(format!("unknown field `{known}`"));
    }
    match (map.get("weights"), map.get("index"), map.get("value")) {
        (Some(w), None, None) => weights(w, m).map(PrefRequest::Weights),
        (None, Some(i), Some(v)) => {
            let index = i
                .as_u64()
                .filter(|&i| (i as usize) < m)
                .ok_or_else(|| format!("`index` must be an integer in 0..{m}, got {i}"))?
                as usize;
            let value = weight(v, "value")?;
            Ok(PrefRequest::Slider { index, value })
        }
        _ => Err("give either `weights` alone, or `index` and `value`".into()),
    }
}

fn weight(v: &Value, what: &str) -> Result<f64, String> {
    // serde_json has no NaN/∞ literals, and numbers out of f64's range fail
    // to parse; strings such as "0.5" or "NaN" are refused here.
    let x = v
        .as_f64()
        .ok_or_else(|| format!("{what} must be a JSON number, got {v}"))?;
    if !(x.is_finite() && (0.0..=1.0).contains(&x)) {
        return Err(format!("{what} must be in [0, 1], got {x}"));
    }
    Ok(x)
}

fn weights(v: &Value, m: usize) -> Result<Vec<f64>, String> {
    let arr = v
        .as_array()
        .ok_or_else(|| format!("`weights` must be an array of {m} numbers"))?;
    if arr.len() != m {
        return Err(format!(
            "`weights` has {} values, the environment has {m} objectives",
            arr.len()
        ));
    }
    let w = arr
        .iter()
        .enumerate()
        .map(|(i, x)| weight(x, &format!("weights[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    let sum: f64 = w.iter().sum();
    if sum <= 0.0 {
        return Err("`weights` are all zero; at least one must be positive".into());
    }
    Ok(w.iter().map(|x| x / sum).collect())
}

/// Sets `w[index] = value` and rescales the other weights to sum to
/// `1 − value`, keeping their ratios; if they are all zero they share it
/// equally. `w` must be on the simplex (as the server's ω always is); the
/// result is too (up to rounding, then renormalised).
pub fn move_slider(w: &[f64], index: usize, value: f64) -> Vec<f64> {
    let m = w.len();
    if m <= 1 {
        return vec![1.0; m];
    }
    let rest = 1.0 - value;
    let others: f64 = w
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != index)
        .map(|(_, x)| x)
        .sum();
    let mut out: Vec<f64> = w
        .iter()
        .enumerate()
        .map(|(j, &x)| {
            if j == index {
                value
            } else if others > 0.0 {
                x * rest / others
            } else {
                rest / (m - 1) as f64
            }
        })
        .collect();
    let sum: f64 = out.iter().sum();
    out.iter_mut().for_each(|x| *x /= sum);
    out
}

/// The ω a request leads to from the current one.
pub fn apply(current: &[f64], req: &PrefRequest) -> Vec<f64> {
    match req {
        PrefRequest::Weights(w) => w.clone(),
        PrefRequest::Slider { index, value } => move_slider(current, *index, *value),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(body: &str) -> String {
        parse(body.as_bytes(), 3).unwrap_err()
    }

    #[test]
    fn valid_requests_parse() {
        assert_eq!(
            parse(br#"{"weights":[0.25,0.25,0.5]}"#, 3).unwrap(),
            PrefRequest::Weights(vec![0.25, 0.25, 0.5])
        );
        // Not on the simplex: normalised.
        assert_eq!(
            parse(br#"{"weights":[0,1,1]}"#, 3).unwrap(),
            PrefRequest::Weights(vec![0.0, 0.5, 0.5])
        );
        assert_eq!(
            parse(br#"{"index":2,"value":0.5}"#, 3).unwrap(),
            PrefRequest::Slider {
                index: 2,
                value: 0.5
            }
        );
        assert!(parse(br#"{"index":0,"value":0}"#, 3).is_ok());
        assert!(parse(br#"{"index":0,"value":1}"#, 3).is_ok());
    }

    #[test]
    fn bad_requests_are_refused_with_a_reason() {
        assert!(err(r#"{"weights":[0.5,0.5,1.5]}"#).contains("[0, 1]"));
        assert!(err(r#"{"weights":[0.5,-0.1,0.5]}"#).contains("[0, 1]"));
        assert!(err(r#"{"weights":[0.5,"0.2",0.3]}"#).contains("number"));
        assert!(err(r#"{"weights":["NaN",0.2,0.3]}"#).contains("number"));
        assert!(err(r#"{"weights":[NaN,0.2,0.3]}"#).contains("JSON"));
        assert!(err(r#"{"weights":[1e999,0.2,0.3]}"#).contains("JSON"));
        assert!(err(r#"{"weights":[0.5,0.5]}"#).contains("3 objectives"));
        assert!(err(r#"{"weights":[0,0,0]}"#).contains("all zero"));
        assert!(err(r#"{"weights":0.5}"#).contains("array"));
        assert!(err(r#"{"index":3,"value":0.5}"#).contains("0..3"));
        assert!(err(r#"{"index":-1,"value":0.5}"#).contains("0..3"));
        assert!(err(r#"{"index":0.5,"value":0.5}"#).contains("0..3"));
        assert!(err(r#"{"index":0,"value":2}"#).contains("[0, 1]"));
        assert!(err(r#"{"index":0,"value":"abc"}"#).contains("number"));
        assert!(err(r#"{"index":0}"#).contains("either"));
        assert!(err(r#"{"weights":[1,0,0],"index":0,"value":1}"#).contains("either"));
        assert!(err(r#"{"weights":[1,0,0],"extra":1}"#).contains("unknown"));
        assert!(err(r#"[1,0,0]"#).contains("object"));
        assert!(err("weights=1,0,0").contains("JSON"));
        assert!(err("").contains("JSON"));
    }

    fn on_simplex(w: &[f64]) {
        assert!(w.iter().all(|x| x.is_finite() && *x >= 0.0), "{w:?}");
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{w:?}");
    }

    #[test]
    fn moving_a_slider_keeps_the_others_ratios() {
        let w = move_slider(&[0.5, 0.25, 0.25], 0, 0.8);
        on_simplex(&w);
        assert!((w[0] - 0.8).abs() < 1e-12);
        assert!((w[1] - 0.1).abs() < 1e-12 && (w[2] - 0.1).abs() < 1e-12);
        let w = move_slider(&[0.2, 0.2, 0.6], 1, 0.0);
        on_simplex(&w);
        assert!((w[0] - 0.25).abs() < 1e-12 && (w[2] - 0.75).abs() < 1e-12);
    }

    #[test]
    fn moving_a_slider_down_from_one_hot_shares_equally() {
        let w = move_slider(&[1.0, 0.0, 0.0, 0.0], 0, 0.4);
        on_simplex(&w);
        assert!((w[0] - 0.4).abs() < 1e-12);
        assert!(w[1..].iter().all(|x| (x - 0.2).abs() < 1e-12));
        let w = move_slider(&[1.0, 0.0, 0.0], 0, 1.0);
        assert_eq!(w, vec![1.0, 0.0, 0.0]);
        assert_eq!(move_slider(&[1.0], 0, 0.3), vec![1.0]);
    }

    #[test]
    fn random_slider_moves_stay_on_the_simplex() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut w = vec![1.0 / 9.0; 9];
        for _ in 0..10_000 {
            let i = rng.random_range(0..9);
            let v = if rng.random_bool(0.1) {
                0.0
            } else {
                rng.random::<f64>()
            };
            w = move_slider(&w, i, v);
            on_simplex(&w);
            assert!((w[i] - v).abs() < 1e-9);
        }
    }
}

//! `d3po-train metrics` end to end: the real binary on files written here,
//! numbers checked against hand computation, bad input checked for a clear
//! message and exit status 1 (never a panic, whose status is 101).

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_d3po-train");

/// A file under the target's temporary directory, unique per test.
fn write_file(name: &str, contents: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("eval_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok_json(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs, expects exit status 1, an `error:` line containing `needle`, and
/// nothing on stdout.
fn fails_with(args: &[&str], needle: &str) {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: expected '{needle}' in: {stderr}"
    );
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
}

fn close(v: &Value, want: f64) -> bool {
    v.as_f64()
        .is_some_and(|x| (x - want).abs() <= 1e-12 * (1.0 + want.abs()))
}

/// Three DST treasures and one dominated point, with a header.
const DST4: &str = "treasure,time\n0.7,-1\n8.2,-3\n11.5,-5\n5,-5\n";

#[test]
fn metrics_of_a_small_front_by_hand() {
    let f = write_file("dst4.csv", DST4.as_bytes());
    let f = f.to_str().unwrap();
    let j = ok_json(&[
        "metrics",
        "--front",
        f,
        "--ref",
        "0,-25",
        "--weight-set",
        "das-dennis",
        "--weights",
        "2",
    ]);
    // Filtered front {(0.7,−1),(8.2,−3),(11.5,−5)}; (5,−5) is dominated.
    assert_eq!(j["input"]["points_read"], 4);
    assert_eq!(j["input"]["points_removed_by_filter"], 1);
    assert_eq!(j["input"]["pareto_filtered"], true);
    assert_eq!(j["input"]["objectives"][1], "time");
    assert_eq!(j["cardinality"], 3);
    // HV: 0.7·24 + 7.5·22 + 3.3·20 = 247.8.
    assert!(close(&j["hv"]["value"], 247.8), "{}", j["hv"]);
    assert_eq!(j["hv"]["method"]["kind"], "exact");
    assert_eq!(j["hv"]["method"]["algorithm"], "sweep2d");
    // EU over (0,1), (½,½), (1,0): −1, max(−0.15, 2.6, 3.25), 11.5 → 13.75/3.
    assert!(close(&j["eu"], 13.75 / 3.0), "{}", j["eu"]);
    assert_eq!(j["eu_weights"]["kind"], "das-dennis");
    assert_eq!(j["eu_weights_count"], 3);
    // SP morl-baselines: (7.5² + 3.3² + 2² + 2²)/2 = 37.57.
    assert!(close(&j["sparsity_morl_baselines"], 37.57));
    // SP paper: (√(7.5²+2²) + √(3.3²+2²))/2.
    let paper = ((7.5f64.powi(2) + 4.0).sqrt() + (3.3f64.powi(2) + 4.0).sqrt()) / 2.0;
    assert!(close(&j["sparsity_paper_app_b"], paper));
    assert_eq!(j["ref_point"][1], -25.0);
}

#[test]
fn defaults_no_header_no_filter_and_stdin() {
    let body = "0.7,-1\n8.2,-3\n11.5,-5\n5,-5\n";
    let f = write_file("dst4_noheader.csv", body.as_bytes());
    let f = f.to_str().unwrap();
    let j = ok_json(&["metrics", "--front", f, "--ref", "0,-25"]);
    assert_eq!(j["input"]["objectives"], Value::Null);
    assert!(close(&j["hv"]["value"], 247.8));
    // Default EU set: 100 Riesz-energy weights, seed 42.
    assert_eq!(j["eu_weights"]["kind"], "energy");
    assert_eq!(j["eu_weights"]["count"], 100);
    assert_eq!(j["eu_weights"]["seed"], 42);
    assert_eq!(j["eu_weights_count"], 100);

    // --no-filter keeps the dominated point: HV unchanged, cardinality 4.
    let j = ok_json(&["metrics", "--front", f, "--ref=0,-25", "--no-filter"]);
    assert_eq!(j["cardinality"], 4);
    assert_eq!(j["input"]["points_removed_by_filter"], 0);
    assert!(close(&j["hv"]["value"], 247.8));

    // `-` reads stdin.
    let mut child = Command::new(BIN)
        .args(["metrics", "--front", "-", "--ref", "0,-25"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(DST4.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(close(&j["hv"]["value"], 247.8));
    assert_eq!(j["cardinality"], 3);
}

#[test]
fn known_front_adds_igd_and_max_utility_loss() {
    let found = write_file("found.csv", b"0.5,0.5\n");
    let known = write_file("known.csv", b"a,b\n0,1\n1,0\n");
    let j = ok_json(&[
        "metrics",
        "--front",
        found.to_str().unwrap(),
        "--ref",
        "0,0",
        "--known-front",
        known.to_str().unwrap(),
        "--weight-set",
        "das-dennis",
        "--weights",
        "2",
    ]);
    // IGD: both known points at distance √½. MUL over (0,1),(½,½),(1,0):
    // losses ½, 0, ½ → ½.
    assert!(close(&j["known_front"]["igd"], 0.5f64.sqrt()));
    assert!(close(&j["known_front"]["max_utility_loss"], 0.5));
    assert_eq!(j["known_front"]["points"], 2);
}

#[test]
fn monte_carlo_is_labelled() {
    let f = write_file("cube.csv", b"1,1,1,1\n");
    let j = ok_json(&[
        "metrics",
        "--front",
        f.to_str().unwrap(),
        "--ref",
        "0,0,0,0",
        "--hv",
        "monte-carlo",
        "--hv-samples",
        "1000",
    ]);
    assert_eq!(j["hv"]["method"]["kind"], "monte-carlo");
    assert_eq!(j["hv"]["method"]["samples"], 1000);
    // The bounding box is the unit cube itself: every sample hits.
    assert!(close(&j["hv"]["value"], 1.0));
}

/// `n` points on the unit simplex in `d` objectives (none dominated), as CSV.
fn simplex_csv(n: usize, d: usize, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut csv = String::new();
    for _ in 0..n {
        let e: Vec<f64> = (0..d).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        let s: f64 = e.iter().sum();
        let row: Vec<String> = e.iter().map(|x| (x / s).to_string()).collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    csv
}

#[test]
fn a_large_front_gets_the_estimate_with_progress_on_stderr_only() {
    // 10⁵ points on the 5-d unit simplex, none dominated: the front
    // at a tenth of its size, one objective more (in 4-d the sweep now
    // computes it exactly, below). This took minutes (a filter that scanned
    // the kept points twice, WFG until its budget ran out, a scan per sample).
    let f = write_file("simplex5.csv", simplex_csv(100_000, 5, 1).as_bytes());
    let args = [
        "metrics",
        "--front",
        f.to_str().unwrap(),
        "--ref",
        "0,0,0,0,0",
        "--hv-samples",
        "100000",
        "--progress-every",
        "0",
    ];
    let out = run(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // stdout is the JSON alone.
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["input"]["points_read"], 100_000);
    assert_eq!(j["input"]["points_removed_by_filter"], 0);
    assert_eq!(j["hv"]["points_used"], 100_000);
    let method = &j["hv"]["method"];
    assert_eq!(method["kind"], "monte-carlo");
    assert!(
        method["reason"].as_str().unwrap().contains("n(n-1)/2"),
        "{method}"
    );
    let value = j["hv"]["value"].as_f64().unwrap();
    let (low, high) = (
        method["ci95"][0].as_f64().unwrap(),
        method["ci95"][1].as_f64().unwrap(),
    );
    assert!(low <= value && value <= high, "{method}");
    // Everything dominated lies below the simplex: volume 1/5! = 1/120.
    assert!(low < 1.0 / 120.0 && value > 0.005, "{value} {method}");
    assert!(
        stderr.contains("metrics: hypervolume is a Monte-Carlo estimate"),
        "{stderr}"
    );
    for line in [
        "metrics: Pareto filter: 0/100000 (0%)",
        "metrics: Pareto filter: 100000/100000 (100%)",
        "metrics: Monte-Carlo hypervolume: 100000/100000 (100%)",
        "95% interval",
    ] {
        assert!(stderr.contains(line), "no '{line}' in: {stderr}");
    }
    // The front is filtered once: the hypervolume trusts the filter's output.
    assert_eq!(
        stderr.matches("metrics: Pareto filter: 0/100000").count(),
        1,
        "{stderr}"
    );
}

#[test]
fn a_large_4d_front_is_exact_and_inside_the_estimates_interval() {
    // The same kind of front in 4-d: the 4-d sweep stays within the default
    // budget, so `auto` is exact; a Monte-Carlo estimate of the same front
    // (independent code: samples and a k-d tree) must cover it.
    let f = write_file("simplex4.csv", simplex_csv(100_000, 4, 1).as_bytes());
    let hv = |kind: &str| {
        ok_json(&[
            "metrics",
            "--front",
            f.to_str().unwrap(),
            "--ref",
            "0,0,0,0",
            "--hv",
            kind,
            "--hv-samples",
            "200000",
        ])["hv"]
            .clone()
    };
    let exact = hv("auto");
    assert_eq!(exact["method"]["kind"], "exact", "{exact}");
    assert_eq!(exact["method"]["algorithm"], "sweep4d", "{exact}");
    assert_eq!(exact["points_used"], 100_000);
    let value = exact["value"].as_f64().unwrap();
    assert!(value < 1.0 / 24.0 && value > 0.03, "{exact}");
    let mc = hv("monte-carlo");
    let ci = &mc["method"]["ci95"];
    let (low, high) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(
        low <= value && value <= high,
        "exact {value}, estimate {mc}"
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let dst = write_file("bad_ok.csv", DST4.as_bytes());
    let dst = dst.to_str().unwrap();
    let ragged = write_file("bad_ragged.csv", b"1,2\n3,4\n5\n");
    let nan = write_file("bad_nan.csv", b"1,2\nnan,4\n");
    let word = write_file("bad_word.csv", b"1,2\n3,four\n");
    let empty = write_file("bad_empty.csv", b"");
    let header_only = write_file("bad_header.csv", b"# nothing\nx,y\n");
    let binary = write_file("bad_binary.csv", &[0xff, 0xfe, 0x00, 0x31]);
    let known_3d = write_file("bad_known3d.csv", b"1,2,3\n");
    let p = |p: &PathBuf| p.to_str().unwrap().to_string();

    fails_with(
        &["metrics", "--front", &p(&ragged), "--ref", "0,0"],
        "line 3 has 1 values, expected 2",
    );
    fails_with(
        &["metrics", "--front", &p(&nan), "--ref", "0,0"],
        "line 2, column 1: NaN or infinite",
    );
    fails_with(
        &["metrics", "--front", &p(&word), "--ref", "0,0"],
        "line 2, column 2: 'four' is not a number",
    );
    fails_with(
        &["metrics", "--front", &p(&empty), "--ref", "0,0"],
        "no points",
    );
    fails_with(
        &["metrics", "--front", &p(&header_only), "--ref", "0,0"],
        "no points",
    );
    fails_with(
        &["metrics", "--front", &p(&binary), "--ref", "0,0"],
        "UTF-8",
    );
    fails_with(
        &[
            "metrics",
            "--front",
            "/nonexistent/front.csv",
            "--ref",
            "0,0",
        ],
        "/nonexistent/front.csv",
    );
    // morl-baselines issue #66: a reference point of the wrong length.
    fails_with(
        &["metrics", "--front", dst, "--ref", "0,-25,3"],
        "reference point has 3 values but the front",
    );
    fails_with(
        &["metrics", "--front", dst, "--ref", "0"],
        "reference point has 1 values but the front",
    );
    fails_with(
        &["metrics", "--front", dst, "--ref", "0,x"],
        "--ref: value 2 ('x') is not a number",
    );
    fails_with(
        &[
            "metrics",
            "--front",
            dst,
            "--ref",
            "0,-25",
            "--progress-every",
            "nan",
        ],
        "--progress-every: NaN is not a number of seconds",
    );
    fails_with(
        &["metrics", "--front", dst, "--ref", "0,NaN"],
        "--ref: value 2 is NaN",
    );
    fails_with(
        &[
            "metrics",
            "--front",
            dst,
            "--ref",
            "0,-25",
            "--weights",
            "0",
        ],
        "at least one weight",
    );
    fails_with(
        &[
            "metrics",
            "--front",
            dst,
            "--ref",
            "0,-25",
            "--weight-set",
            "dirichlet",
            "--weights",
            "100000000000",
        ],
        "more than the 10000000 allowed",
    );
    fails_with(
        &[
            "metrics",
            "--front",
            dst,
            "--ref",
            "0,-25",
            "--known-front",
            &p(&known_3d),
        ],
        "known front",
    );
}

#[test]
fn missing_arguments_are_usage_errors_not_panics() {
    let out = run(&["metrics", "--front", "x.csv"]);
    assert_eq!(out.status.code(), Some(2), "clap's usage error status");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--ref"));
}

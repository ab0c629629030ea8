//! `d3po-train demo` end to end without a browser: the real binary (server +
//! supervised policy process over iceoryx2) driven over HTTP. Checks that
//! bad slider requests get 400 with a message and publish nothing, that a
//! good one reaches the policy (its applied sequence number follows), and
//! the start-up errors (model/env mismatch, port in use), and that only the
//! demo's own page gets in (Host, Origin, token, content type; issue 17).
//!
//! The page itself is tested in headless Chromium: tests/browser/run.sh.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use d3po_train::algo::ActionSquash;
use d3po_train::algo::agent::{Actor, Head};
use d3po_train::env::{EnvOptions, make};
use rand::SeedableRng;
use serde_json::{Value, json};

const BIN: &str = env!("CARGO_BIN_EXE_d3po-train");
/// Upper bound on every wait; a healthy run needs a fraction of it. Not a
/// timing assertion: only a way to fail instead of hanging.
const PATIENCE: Duration = Duration::from_secs(60);

/// An untrained building-9d model (random weights, tanh squash): enough to
/// drive the demo; no training needed.
fn model_file(name: &str) -> PathBuf {
    let spec = make("building-9d", EnvOptions::new())
        .unwrap()
        .spec()
        .clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let actor = Actor::new(
        spec.obs_dim() + spec.reward_dim(),
        &[16],
        Head::Gaussian { dim: 23 },
        -1.0,
        &mut rng,
    )
    .unwrap();
    let bytes =
        d3po_train::algo::export::encode(&actor, None, 10.0, ActionSquash::Tanh, &spec).unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("demo_server");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The running demo; killed (and its policy process with it) on drop.
struct Demo {
    child: Child,
    addr: String,
    /// The run's token, from the printed URL.
    token: String,
}

impl Demo {
    fn start(model: &Path) -> Demo {
        let mut child = Command::new(BIN)
            .args([
                "demo",
                "--model",
                model.to_str().unwrap(),
                "--port",
                "0",
                "--speed",
                "200",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let (addr, token) = line
            .trim()
            .strip_prefix("d3po demo listening on http://")
            .and_then(|s| s.split_once("/?token="))
            .unwrap_or_else(|| panic!("unexpected first line: {line:?}"));
        let (addr, token) = (addr.to_owned(), token.to_owned());
        Demo { child, addr, token }
    }

    /// One request as the page sends it (own Host, JSON, the token):
    /// (status, JSON body).
    fn request(&self, method: &str, path: &str, body: &str) -> (u16, Value) {
        let (status, payload) = self.raw(
            method,
            path,
            &[
                ("Host", &self.addr),
                ("Content-Type", "application/json"),
                ("X-D3PO-Token", &self.token),
            ],
            body,
        );
        (
            status,
            serde_json::from_str(&payload).unwrap_or(Value::Null),
        )
    }

    /// One HTTP/1.1 request with exactly these headers (plus Connection and
    /// Content-Length), connection closed after: (status, body).
    fn raw(&self, method: &str, path: &str, headers: &[(&str, &str)], body: &str) -> (u16, String) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        let mut head = format!("{method} {path} HTTP/1.1\r\nConnection: close\r\n");
        for (k, v) in headers {
            head += &format!("{k}: {v}\r\n");
        }
        write!(s, "{head}Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        let mut raw = String::new();
        s.read_to_string(&mut raw).unwrap();
        let status: u16 = raw[9..12].parse().unwrap();
        let payload = raw.split_once("\r\n\r\n").map_or("", |(_, b)| b);
        (status, payload.to_owned())
    }

    fn state(&self) -> Value {
        let (status, v) = self.request("GET", "/api/state", "");
        assert_eq!(status, 200);
        v
    }

    fn wait_for(&self, what: &str, cond: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            let s = self.state();
            if cond(&s) {
                return s;
            }
            assert!(
                start.elapsed() < PATIENCE,
                "gave up waiting for {what}: {s}"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Demo {
    fn drop(&mut self) {
        // The policy process exits by itself once its parent is gone.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn slider_requests_are_checked_and_reach_the_policy() {
    let demo = Demo::start(&model_file("untrained.d3po"));
    let s = demo.wait_for("the policy to apply the initial ω", |s| {
        s["frames"].as_u64() > Some(0) && s["applied_seq"] == s["seq"]
    });
    let seq = s["seq"].as_u64().unwrap();

    for bad in [
        r#"{"weights":[2,0,0,0,0,0,0,0,0]}"#,
        r#"{"weights":[-0.5,1,0,0,0,0,0,0,0]}"#,
        r#"{"weights":["a",1,0,0,0,0,0,0,0]}"#,
        r#"{"weights":[0,0,0,0,0,0,0,0,0]}"#,
        r#"{"weights":[1,0,0]}"#,
        r#"{"weights":[NaN,1,0,0,0,0,0,0,0]}"#,
        r#"{"index":0,"value":1.01}"#,
        r#"{"index":0,"value":"0.5"}"#,
        r#"{"index":9,"value":0.5}"#,
        r#"{"index":0}"#,
        "not json",
    ] {
        let (status, body) = demo.request("POST", "/api/pref", bad);
        assert_eq!(status, 400, "{bad} → {body}");
        assert!(
            body["error"].as_str().is_some_and(|m| !m.is_empty()),
            "{bad}: no message in {body}"
        );
    }
    let (status, _) = demo.request("POST", "/api/control", r#"{"steps_per_second":"fast"}"#);
    assert_eq!(status, 400);
    let after = demo.state();
    assert_eq!(
        after["seq"].as_u64(),
        Some(seq),
        "a bad request published ω"
    );
    assert_eq!(after["applied_seq"].as_u64(), Some(seq));

    // A slider move: renormalised on the server, published, applied.
    let (status, body) = demo.request(
        "POST",
        "/api/pref",
        &json!({"index": 3, "value": 0.6}).to_string(),
    );
    assert_eq!(status, 200, "{body}");
    assert_eq!(body["seq"].as_u64(), Some(seq + 1));
    let w: Vec<f64> = serde_json::from_value(body["pref"].clone()).unwrap();
    assert!((w[3] - 0.6).abs() < 1e-12 && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(
        w.iter()
            .enumerate()
            .all(|(i, x)| i == 3 || (x - 0.05).abs() < 1e-12)
    );
    demo.wait_for("the policy to apply the slider move", |s| {
        s["applied_seq"].as_u64() == Some(seq + 1)
    });

    // Pause is state the server keeps and reports.
    let (status, body) = demo.request("POST", "/api/control", r#"{"action":"pause"}"#);
    assert_eq!((status, &body["paused"]), (200, &json!(true)));
}

#[test]
fn the_page_and_its_assets_are_served_from_the_binary() {
    let demo = Demo::start(&model_file("assets.d3po"));
    let mut s = TcpStream::connect(&demo.addr).unwrap();
    // The page needs no token (it holds no secret), but its own Host.
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
        demo.addr
    )
    .unwrap();
    let mut page = String::new();
    s.read_to_string(&mut page).unwrap();
    assert!(page.starts_with("HTTP/1.1 200"), "{page}");
    assert!(page.contains("/app.js") && page.contains("id=\"sliders\""));
    let (status, meta) = demo.request("GET", "/api/meta", "");
    assert_eq!(status, 200);
    assert_eq!(meta["env_id"], "building-9d");
    assert_eq!(meta["render"]["kind"], "building");
    assert_eq!(meta["render"]["zones"].as_array().map(Vec::len), Some(23));
    let port = demo.addr.rsplit(':').next().unwrap();
    assert_eq!(meta["services"]["pref"], format!("d3po/demo/p{port}/pref"));

    // Stopping the server soon after start-up leaves no policy process behind.
    let s = demo.wait_for("a policy process", |s| s["policy"]["pid"].is_u64());
    let pid = s["policy"]["pid"].as_u64().unwrap();
    drop(demo);
    let start = Instant::now();
    while alive(pid) {
        assert!(
            start.elapsed() < PATIENCE,
            "policy process {pid} outlived the server"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Issue 17, part 5: any page in the user's browser could pause the demo
/// (`curl -H 'Content-Type: text/plain' -H 'Host: evil.example' -H 'Origin:
/// http://evil.example' -d '{"action":"pause"}' …/api/control` → 200), and a
/// DNS-rebinding page could read the state and the model path. Each way in
/// is tried alone, with everything else as the page sends it.
#[test]
fn only_the_demos_own_page_gets_in() {
    let demo = Demo::start(&model_file("guard.d3po"));
    let port = demo.addr.rsplit(':').next().unwrap().to_owned();
    let (addr, token) = (demo.addr.as_str(), demo.token.as_str());
    assert_eq!(token.len(), 32, "token {token:?}");
    let pause = r#"{"action":"pause"}"#;
    let page_origin = format!("http://{addr}");
    let refused = |what: &str, (status, body): (u16, String), needle: &str| {
        assert_eq!(status, 403, "{what}: {body}");
        assert!(
            body.contains(needle),
            "{what}: expected '{needle}' in {body:?}"
        );
        assert!(!body.contains("guard.d3po"), "{what}: leaks the model path");
    };

    // Foreign Host (DNS rebinding), with the right token: nothing to read.
    for path in ["/api/state", "/api/meta"] {
        for host in [
            "evil.example",
            &format!("evil.example:{port}"),
            "127.0.0.1:1",
        ] {
            let r = demo.raw("GET", path, &[("Host", host), ("X-D3PO-Token", token)], "");
            refused(&format!("GET {path} Host {host}"), r, "Host");
        }
    }
    let no_host = demo.raw("GET", "/api/state", &[("X-D3PO-Token", token)], "");
    refused("no Host", no_host, "Host");

    // Foreign Origin on a POST that is otherwise the page's.
    for origin in [
        "http://evil.example",
        "null",
        &format!("http://127.0.0.1:{}", 1),
    ] {
        let r = demo.raw(
            "POST",
            "/api/control",
            &[
                ("Host", addr),
                ("Origin", origin),
                ("Content-Type", "application/json"),
                ("X-D3PO-Token", token),
            ],
            pause,
        );
        refused(&format!("Origin {origin}"), r, "cross-origin");
    }

    // text/plain (what a cross-site form or a simple fetch can send).
    for ct in [
        None,
        Some("text/plain"),
        Some("application/x-www-form-urlencoded"),
    ] {
        let mut headers = vec![
            ("Host", addr),
            ("Origin", &page_origin),
            ("X-D3PO-Token", token),
        ];
        headers.extend(ct.map(|ct| ("Content-Type", ct)));
        let r = demo.raw("POST", "/api/control", &headers, pause);
        refused(&format!("Content-Type {ct:?}"), r, "application/json");
    }

    // No token, or a wrong one, on every API route.
    let wrong = "0".repeat(32);
    for (method, path) in [
        ("GET", "/api/state"),
        ("GET", "/api/meta"),
        ("GET", "/api/events"),
        ("POST", "/api/control"),
        ("POST", "/api/pref"),
    ] {
        let json = ("Content-Type", "application/json");
        for headers in [
            vec![("Host", addr), json],
            vec![("Host", addr), json, ("X-D3PO-Token", &wrong)],
            vec![("Host", addr), json, ("X-D3PO-Token", &token[..31])],
        ] {
            let r = demo.raw(method, path, &headers, pause);
            refused(&format!("{method} {path} {headers:?}"), r, "token");
        }
        let r = demo.raw(
            method,
            &format!("{path}?token={wrong}"),
            &[("Host", addr), json],
            pause,
        );
        refused(&format!("{method} {path}?token=wrong"), r, "token");
    }

    // The issue's reproduction, all at once.
    let r = demo.raw(
        "POST",
        "/api/control",
        &[
            ("Host", "evil.example"),
            ("Origin", "http://evil.example"),
            ("Content-Type", "text/plain"),
        ],
        pause,
    );
    assert_eq!(r.0, 403, "{}", r.1);
    assert_eq!(
        demo.state()["paused"],
        json!(false),
        "a refused request paused the demo"
    );

    // The page's own flow: the printed address or localhost, the page's own
    // Origin, the token as a header or in the query (the printed URL, EventSource).
    let (status, page) = demo.raw("GET", &format!("/?token={token}"), &[("Host", addr)], "");
    assert_eq!(status, 200);
    assert!(page.contains("/app.js"));
    let local = format!("localhost:{port}");
    let (status, meta) = demo.raw(
        "GET",
        &format!("/api/meta?token={token}"),
        &[("Host", &local)],
        "",
    );
    assert_eq!(status, 200, "{meta}");
    assert!(meta.contains("guard.d3po"));
    let (status, body) = demo.raw(
        "POST",
        "/api/control",
        &[
            ("Host", addr),
            ("Origin", &page_origin),
            ("Content-Type", "application/json; charset=utf-8"),
            ("X-D3PO-Token", token),
        ],
        pause,
    );
    assert_eq!(status, 200, "{body}");
    assert_eq!(demo.state()["paused"], json!(true));
    let local_origin = format!("http://{local}");
    let (status, body) = demo.raw(
        "POST",
        "/api/control",
        &[
            ("Host", &local),
            ("Origin", &local_origin),
            ("Content-Type", "application/json"),
            ("X-D3PO-Token", token),
        ],
        r#"{"action":"resume"}"#,
    );
    assert_eq!(status, 200, "{body}");
    assert_eq!(demo.state()["paused"], json!(false));
    let events = event_stream_head(&demo.addr, &format!("/api/events?token={token}"));
    assert!(
        events.starts_with("HTTP/1.1 200") && events.contains("event: state"),
        "{events}"
    );
}

/// The start of a server-sent event stream (read until the first event).
fn event_stream_head(addr: &str, path: &str) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(PATIENCE)).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nAccept: text/event-stream\r\n\r\n"
    )
    .unwrap();
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    while !String::from_utf8_lossy(&got).contains("\n\n") {
        match s.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
        }
    }
    String::from_utf8_lossy(&got).into_owned()
}

/// The process exists and is not a zombie waiting to be reaped.
fn alive(pid: u64) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        stat.rsplit(')')
            .next()
            .is_some_and(|rest| !rest.trim_start().starts_with('Z'))
    })
}

fn fails_with(args: &[&str], needle: &str) {
    let out = Command::new(BIN).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: expected '{needle}' in: {stderr}"
    );
}

#[test]
fn start_up_errors_are_clear() {
    let model = model_file("errors.d3po");
    let m = model.to_str().unwrap();
    fails_with(
        &[
            "demo",
            "--model",
            m,
            "--env",
            "deep-sea-treasure-v0",
            "--port",
            "0",
        ],
        "the model expects 29 observations and 9 objectives",
    );
    fails_with(
        &["demo", "--model", "/nonexistent/model.d3po"],
        "reading the model",
    );
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    fails_with(&["demo", "--model", m, "--port", &port], "already in use");
    fails_with(
        &["demo", "--model", m, "--port", "0", "--speed", "0"],
        "--speed",
    );
}

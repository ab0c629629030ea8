//! The preference channel across processes: a child publisher driven over a
//! pipe (so every update is observed), subscribers in this process.
//!
//! The child is this test binary re-run with `D3PO_IPC_CHILD` set, executing
//! only `child_publisher`.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use d3po_infer::Error;
use d3po_infer::Preference;
use d3po_infer::ipc::{IpcError, PrefPublisher, PrefSubscriber, PrefUpdate};

/// A service name no other test (or earlier CI run) uses.
fn unique_service() -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!(
        "d3po-test/{}-{}-{nanos}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

fn is_child() -> bool {
    std::env::var_os("D3PO_IPC_CHILD").is_some()
}

/// The preference the child publishes for step `k` (unnormalised on purpose).
fn pref_for(k: u32) -> [f32; 3] {
    [1.0 + k as f32, 2.0, 3.0 + (k % 3) as f32]
}

/// Independent normalisation (f64 sum), as `Preference::new` documents it.
fn normalised(raw: [f32; 3]) -> [f32; 3] {
    let s: f64 = raw.iter().map(|&v| v as f64).sum();
    raw.map(|v| (v as f64 / s) as f32)
}

/// Polls until something other than `Unchanged` arrives (bounded: a lost
/// update fails the test instead of hanging it).
fn next_update(sub: &mut PrefSubscriber) -> PrefUpdate {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        match sub.poll() {
            PrefUpdate::Unchanged if Instant::now() < deadline => {
                std::thread::sleep(Duration::from_micros(50))
            }
            other => return other,
        }
    }
}

struct ChildPublisher {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl ChildPublisher {
    fn spawn(service: &str) -> Self {
        let exe = std::env::current_exe().unwrap();
        let mut child = Command::new(exe)
            .args([
                "--exact",
                "child_publisher",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("D3PO_IPC_CHILD", service)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = BufReader::new(child.stdout.take().unwrap());
        ChildPublisher {
            child,
            stdin,
            stdout,
        }
    }

    /// Reads lines until the child's next reply (the harness prints its own lines).
    fn reply(&mut self) -> String {
        loop {
            let mut line = String::new();
            assert!(
                self.stdout.read_line(&mut line).unwrap() > 0,
                "child exited"
            );
            // The harness may print "test child_publisher ... " on the same line.
            if let Some(at) = line.find("reply ") {
                return line[at + "reply ".len()..].trim().to_owned();
            }
        }
    }

    /// Sends one command and returns the child's reply.
    fn command(&mut self, cmd: &str) -> String {
        writeln!(self.stdin, "{cmd}").unwrap();
        self.stdin.flush().unwrap();
        self.reply()
    }
}

/// Runs only inside the child: obeys commands on stdin, one reply line each.
#[test]
fn child_publisher() {
    let Some(service) = std::env::var_os("D3PO_IPC_CHILD") else {
        return;
    };
    let mut publ = PrefPublisher::open(service.to_str().unwrap()).unwrap();
    println!("reply open {}", publ.seq());
    for line in std::io::stdin().lock().lines() {
        let line = line.unwrap();
        let mut words = line.split_whitespace();
        let verb = words.next().unwrap_or("");
        let arg = words.next().and_then(|k| k.parse::<u32>().ok());
        let reply = match (verb, arg) {
            ("valid", Some(k)) => format!("{}", publ.publish(&pref_for(k)).unwrap()),
            // What a buggy or foreign writer could put there.
            ("nan", _) => format!("{}", publ.publish_unchecked(&[0.5, f32::NAN, 0.5]).unwrap()),
            ("zero", _) => format!("{}", publ.publish_unchecked(&[0.0, 0.0, 0.0]).unwrap()),
            ("negative", _) => format!("{}", publ.publish_unchecked(&[0.5, -1.0, 0.5]).unwrap()),
            // The checked path refuses these without using a sequence number.
            ("checked-nan", _) => match publ.publish(&[f32::NAN, 1.0, 1.0]) {
                Err(IpcError::InvalidPreference(_)) => format!("refused {}", publ.seq()),
                other => format!("unexpected {other:?}"),
            },
            _ => "unknown".to_owned(),
        };
        println!("reply {reply}");
    }
}

#[test]
fn updates_arrive_in_order_invalid_rejected_and_publisher_death_survived() {
    if is_child() {
        return;
    }
    let service = unique_service();
    // Two controllers on one service, opened before any publisher exists.
    let mut sub = PrefSubscriber::open(&service).unwrap();
    let mut sub2 = PrefSubscriber::open(&service).unwrap();
    assert_eq!(sub.poll(), PrefUpdate::Unchanged);

    let mut child = ChildPublisher::spawn(&service);
    assert_eq!(child.reply(), "open 0");
    let mut last_seq = 0;
    for k in 0..20u32 {
        let cmd = match k {
            5 => "nan".to_owned(),
            9 => "zero".to_owned(),
            13 => "negative".to_owned(),
            _ => format!("valid {k}"),
        };
        let seq: u64 = child.command(&cmd).parse().unwrap();
        assert_eq!(seq, last_seq + 1, "sequence numbers are consecutive");
        last_seq = seq;
        for s in [&mut sub, &mut sub2] {
            match (k, next_update(s)) {
                (5 | 9 | 13, PrefUpdate::Rejected { seq: got, error }) => {
                    assert_eq!(got, seq);
                    let want = match k {
                        5 => Error::PrefNonFinite { index: 1 },
                        9 => Error::PrefZero,
                        _ => Error::PrefNegative { index: 1 },
                    };
                    assert_eq!(error, want);
                }
                (k, PrefUpdate::Changed { seq: got, pref }) if !matches!(k, 5 | 9 | 13) => {
                    assert_eq!(got, seq);
                    assert_eq!(pref.as_slice(), &normalised(pref_for(k)));
                }
                (_, other) => panic!("step {k}: unexpected {other:?}"),
            }
            assert_eq!(s.poll(), PrefUpdate::Unchanged, "each update reported once");
        }
    }
    assert_eq!(child.command("checked-nan"), format!("refused {last_seq}"));
    assert_eq!(sub.poll(), PrefUpdate::Unchanged);

    // A second live publisher is refused: one writer at a time.
    assert!(matches!(
        PrefPublisher::open(&service),
        Err(IpcError::PublisherBusy)
    ));

    // Kill the publisher without letting it clean up.
    child.child.kill().unwrap();
    child.child.wait().unwrap();
    for _ in 0..100 {
        assert_eq!(sub.poll(), PrefUpdate::Unchanged);
    }
    assert_eq!(sub.last_seq(), last_seq);

    // A new publisher takes over (dead-node cleanup frees the writer slot)
    // and continues the sequence.
    let mut publ = PrefPublisher::open(&service).unwrap();
    assert_eq!(publ.seq(), last_seq);
    assert_eq!(publ.other_nodes(), 2);
    let seq = publ.publish(&[0.0, 0.0, 1.0]).unwrap();
    assert_eq!(seq, last_seq + 1);
    let want = Preference::new(&[0.0, 0.0, 1.0]).unwrap();
    for s in [&mut sub, &mut sub2] {
        assert_eq!(next_update(s), PrefUpdate::Changed { seq, pref: want });
    }
}

#[test]
fn a_value_survives_its_publisher_and_reaches_late_subscribers() {
    if is_child() {
        return;
    }
    let service = unique_service();
    let mut early = PrefSubscriber::open(&service).unwrap();
    {
        let mut publ = PrefPublisher::open(&service).unwrap();
        assert_eq!(publ.other_nodes(), 1);
        assert_eq!(publ.publish(&[1.0, 3.0]).unwrap(), 1);
    } // publisher gone: the value lives in the service, held by `early`
    let mut late = PrefSubscriber::open(&service).unwrap();
    let want = Preference::new(&[0.25, 0.75]).unwrap();
    for s in [&mut early, &mut late] {
        assert_eq!(s.poll(), PrefUpdate::Changed { seq: 1, pref: want });
        assert_eq!(s.poll(), PrefUpdate::Unchanged);
    }
}

#[test]
fn bad_service_names_are_errors() {
    if is_child() {
        return;
    }
    assert!(matches!(
        PrefSubscriber::open(""),
        Err(IpcError::ServiceName(_))
    ));
    let long = "x".repeat(300);
    assert!(matches!(
        PrefPublisher::open(&long),
        Err(IpcError::ServiceName(_))
    ));
}

//! Test support shared by the test binaries (each includes it with `mod common;`).

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

/// Makes sure the MO-Gymnasium bridge's venv (`.venv` at the workspace root)
/// exists, once per test binary, by running `scripts/setup-python.sh`: the one
/// bootstrap for tests, CI and users. The script is idempotent and holds a
/// lock across processes while it builds, so test binaries running at the
/// same time (any `--test-threads`, cargo-nextest) neither race nor install
/// twice. Tests that need Python call this first and fail, never skip, when
/// the venv cannot be made; the panic carries the script's own explanation
/// (no `python3`, no PyPI, a broken install).
#[allow(dead_code)] // not every test binary that includes this module needs Python
pub fn python_env() {
    static READY: OnceLock<()> = OnceLock::new();
    READY.get_or_init(|| setup_python(&[]));
}

/// `scripts/setup-python.sh ARGS…` (a venv dir and an extra requirements
/// file, or nothing for the bridge's `.venv`), panicking with its output if
/// it fails.
pub fn setup_python(args: &[&str]) {
    // The workspace root is above the including crate (d3po-train, or the
    // Python package's crate inside it).
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|dir| dir.join("scripts/setup-python.sh"))
        .find(|script| script.is_file())
        .expect("scripts/setup-python.sh above the crate (a checkout of the workspace)");
    let out = match Command::new("bash").arg(&script).args(args).output() {
        Ok(out) => out,
        Err(e) => panic!("cannot run bash {}: {e}", script.display()),
    };
    assert!(
        out.status.success(),
        "this test needs a Python env, and {} {} could not make it ({}):\n{}{}",
        script.display(),
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
}

/// `f(seed)` for every seed, each on its own thread (a run is
/// single-threaded and seeded, so this only saves wall time), in seed order.
#[allow(dead_code)] // used by the learning tests only
pub fn per_seed<T: Send>(seeds: &[u64], f: impl Fn(u64) -> T + Sync) -> Vec<T> {
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = seeds.iter().map(|&s| scope.spawn(move || f(s))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The median (the mean of the middle two for an even count).
#[allow(dead_code)] // used by the learning tests only
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

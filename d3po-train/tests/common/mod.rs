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
pub fn python_env() {
    static READY: OnceLock<()> = OnceLock::new();
    READY.get_or_init(|| {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/setup-python.sh");
        let out = match Command::new("bash").arg(&script).output() {
            Ok(out) => out,
            Err(e) => panic!("cannot run bash {}: {e}", script.display()),
        };
        assert!(
            out.status.success(),
            "this test needs the Python env of the MO-Gymnasium bridge, and {} could not \
             make it ({}):\n{}{}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
    });
}

//! Which Python runs the workers, and what to tell the user when it is
//! missing or lacks the packages.
//!
//! Order: `$D3PO_PYTHON`; `./.venv/bin/python` (the venv `scripts/setup-python.sh`
//! makes at the repository root, when run from there); the same venv at the
//! workspace this binary was built from; `python3` on `PATH`.

use std::path::{Path, PathBuf};

/// A Python interpreter and where the choice came from.
#[derive(Clone, Debug)]
pub struct Python {
    /// Executable.
    pub path: PathBuf,
    /// Why this one (for error messages).
    pub origin: &'static str,
}

/// What to install, said once for every error that needs it.
pub const SETUP_HINT: &str = "run `scripts/setup-python.sh` (creates .venv with mo-gymnasium==1.3.2, \
gymnasium[mujoco,box2d]==1.4.0), or point D3PO_PYTHON at a Python that has them";

/// Finds the interpreter (see the module docs).
pub fn find() -> Result<Python, String> {
    if let Some(p) = std::env::var_os("D3PO_PYTHON") {
        let path = PathBuf::from(p);
        return if is_executable(&path) {
            Ok(Python {
                path,
                origin: "$D3PO_PYTHON",
            })
        } else {
            Err(format!(
                "D3PO_PYTHON={} is not an executable file",
                path.display()
            ))
        };
    }
    let local = PathBuf::from(".venv/bin/python");
    if is_executable(&local) {
        return Ok(Python {
            path: local,
            origin: "./.venv",
        });
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if is_executable(&built) {
        return Ok(Python {
            path: built,
            origin: "the workspace's .venv",
        });
    }
    for dir in std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()) {
        let path = dir.join("python3");
        if is_executable(&path) {
            return Ok(Python {
                path,
                origin: "python3 on PATH",
            });
        }
    }
    Err(format!("no Python found: {SETUP_HINT}"))
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

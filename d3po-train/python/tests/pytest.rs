//! The Python package's test suite (pytest, `test_*.py` beside this file),
//! run by `cargo test` like every other test: makes `.venv-package` (the
//! bridge's packages plus `requirements-test.txt`: pytest, moocore, pymoo,
//! Ray) through `scripts/setup-python.sh`, installs the package into it with
//! a plain `pip install d3po-train/python` (maturin, a release build into
//! `target/python-package`: the workspace's own target directory is locked
//! by the `cargo test` running this), then runs pytest.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "../../tests/common/mod.rs"]
mod common;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(what: &str, cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn the_python_package_installs_with_pip_and_passes_its_pytest_suite() {
    let repo = repo();
    common::setup_python(&[".venv-package", "d3po-train/python/requirements-test.txt"]);
    let python = repo.join(".venv-package/bin/python");
    // `--no-deps`: numpy is in the venv already; `--force-reinstall`: the
    // version number does not change with the code, the build must be used.
    run(
        "pip install d3po-train/python",
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--no-deps",
                "--force-reinstall",
            ])
            .arg(repo.join("d3po-train/python"))
            .env("CARGO_TARGET_DIR", repo.join("target/python-package"))
            .current_dir(&repo),
    );
    let out = run(
        "pytest d3po-train/python/tests",
        Command::new(&python)
            .args([
                "-m",
                "pytest",
                "-q",
                "-p",
                "no:cacheprovider",
                "--durations=5",
            ])
            .arg(repo.join("d3po-train/python/tests"))
            .env_remove("D3PO_CLI")
            // Outside the source tree: `import d3po` must find the installed
            // package (with its extension), not d3po-train/python/d3po, which
            // has no extension in a clone and a stale one wherever a
            // `maturin develop` or an older checkout left one (a tracked .so
            // did once; *.so is ignored now, but a local build still shadows).
            .current_dir(std::env::temp_dir()),
    );
    println!("{}", String::from_utf8_lossy(&out.stdout));
}

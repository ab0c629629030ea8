"""The type stubs of the extension module match it (mypy's stubtest): a
function, argument or class added in Rust and not in `_native.pyi`, or the
other way round, fails here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def test_native_stubs_match_the_module(tmp_path: Path) -> None:
    # From an empty directory, so the installed package is the one checked.
    done = subprocess.run([sys.executable, "-m", "mypy.stubtest", "d3po._native"],
                          cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr

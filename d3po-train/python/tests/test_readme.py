"""README.md's Python example runs as written, in order, on a fresh install
(as tests/readme.rs does for the Rust block)."""

from __future__ import annotations

from pathlib import Path

import pytest


def python_block(readme: str) -> str:
    section = readme.split("\n## Python\n", 1)[1]
    return section.split("```python\n", 1)[1].split("\n```", 1)[0]


def test_the_readme_python_example_runs(repo: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code = python_block((repo / "README.md").read_text())
    assert "d3po.train(" in code and "Policy.load(" in code, "the block this test runs"
    monkeypatch.chdir(tmp_path)
    names: dict = {}
    exec(compile(code, "README.md (## Python)", "exec"), names)  # noqa: S102 - the README's own code
    assert isinstance(names["action"], int)
    assert names["actions"].shape == (8,)
    assert (tmp_path / "runs" / "dst" / "model.d3po").is_file()

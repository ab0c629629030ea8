"""Shared fixtures: paths into the repository and one small trained run."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def example_model() -> Path:
    """The building-9d-shaped continuous model of d3po-infer's tests
    (random weights; 29 observations, 9 objectives, 23 actions)."""
    return REPO / "d3po-infer" / "tests" / "data" / "example.d3po"


@pytest.fixture(scope="session")
def dst_run(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A short deep-sea-treasure run through `d3po.train` (≈ 1 s)."""
    import d3po

    out = tmp_path_factory.mktemp("dst") / "run"
    return d3po.train("deep-sea-treasure-v0", 20_000, seed=101, out=out, quiet=True)


def pytest_report_header(config: pytest.Config) -> str:
    import d3po

    return f"d3po {d3po.__version__} from {Path(d3po.__file__).parent}; D3PO_CLI={os.environ.get('D3PO_CLI', '(python -m d3po)')}"

"""The Rust trainer and evaluator in this process: the ``d3po-train train``
and ``eval`` commands, with their run directories, reports and progress
lines (on the process's stderr: a terminal, or a notebook server's log)."""

from __future__ import annotations

import json
import numbers
import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal, Mapping

from d3po import _native

__all__ = ["evaluate", "train"]

Preset = Literal["paper", "paper-literal", "authors"]
Protocol = Literal["paper", "authors"]


def _value(v: Any) -> str:
    # The CLI reads a `--set` value as a JSON literal if it parses, else a string.
    if isinstance(v, str):
        return v
    if isinstance(v, tuple):
        v = list(v)
    return json.dumps(v)


def _integer(name: str, v: Any, least: int) -> str:
    """An integer argument as the CLI reads it (a u64), or ValueError naming it."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or not least <= int(v) < 2**64:
        raise ValueError(f"{name} must be an integer in [{least}, 2**64), not {v!r}")
    return str(int(v))


@contextmanager
def _bridge_python():
    """Python envs (``gym:ID``) run in worker processes of an interpreter the
    Rust side finds from ``$D3PO_PYTHON`` first: inside the package, that is
    this interpreter (the one with the package, and where ``pip install
    mo-gymnasium`` went), unless the caller set it."""
    if "D3PO_PYTHON" in os.environ or not sys.executable:
        yield
        return
    os.environ["D3PO_PYTHON"] = sys.executable
    try:
        yield
    finally:
        os.environ.pop("D3PO_PYTHON", None)


def _options(options: Mapping[str, Any] | None) -> list[str]:
    args: list[str] = []
    for k, v in (options or {}).items():
        args += ["--option", f"{k}={_value(v)}"]
    return args


def train(
    env: str,
    steps: int,
    seed: int = 0,
    out: str | os.PathLike[str] | None = None,
    preset: Preset = "paper",
    *,
    options: Mapping[str, Any] | None = None,
    config: str | os.PathLike[str] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    quiet: bool = False,
    threads: int | None = None,
    **overrides: Any,
) -> dict[str, Any]:
    """Trains a preference-conditioned policy with D3PO (``d3po-train
    train``) and returns the run's final evaluation report (``eval.json``)
    with ``"run_dir"`` added.

    ``env``: an id of ``d3po-train env list`` (``gym:ID`` for a Python
    MO-Gymnasium env). ``steps``: environment steps in total. ``out``: the
    run directory (default ``runs/ENV-sSEED``). ``preset``: the starting
    hyper-parameters; ``config`` a TOML file of overrides; ``**overrides``
    hyper-parameters by name (``lr=1e-3, hidden=[64, 64]``), as ``--set``.
    ``options``: env options (``--option``). ``resume=True`` continues the
    run saved in ``out`` up to ``steps`` in total. ``threads``: threads that
    step native envs and run the evaluations (default: one per core); the
    results do not depend on it.

    A directory that holds a run (its ``checkpoint.json`` or ``model.d3po``)
    is refused with :class:`d3po.D3poError` unless ``resume=True`` continues
    it or ``overwrite=True`` replaces it (``--overwrite``: the old run's
    files are removed first); a missing or empty directory is fine. So a
    loop over settings with the default ``out`` cannot silently keep only
    its last run.

    Progress and the closing summary go to stderr unless ``quiet``. Ctrl-C lets the update under
    way finish, saves the checkpoint and raises KeyboardInterrupt; call again
    with ``resume=True`` to continue (a second Ctrl-C ends the process at
    once, as in the CLI). Failures raise :class:`d3po.D3poError` with the
    CLI's message (a checkpoint to resume from is saved and named when
    there is one); arguments it rejects raise ValueError.
    """
    if out is None:
        out = Path("runs") / f"{env.replace('/', '_').replace(':', '_')}-s{seed}"
    out = Path(out)
    args = ["train", "--env", env, "--steps", _integer("steps", steps, 0)]
    seed_arg = _integer("seed", seed, 0)
    if resume:
        args += ["--resume", str(out)]
    else:
        args += ["--seed", seed_arg, "--out", str(out), "--preset", preset]
        if config is not None:
            args += ["--config", str(config)]
        for k, v in overrides.items():
            args += ["--set", f"{k}={_value(v)}"]
        args += _options(options)
    if resume and (overrides or options or config is not None):
        raise ValueError("resume=True takes the hyper-parameters and env options from the checkpoint; pass none")
    if resume and overwrite:
        raise ValueError("resume=True continues the run in `out`, overwrite=True replaces it: pass one")
    if overwrite:
        args.append("--overwrite")
    if quiet:
        args.append("--quiet")
    args += _threads(threads)
    with _bridge_python():
        _native.run(args)
    report = json.loads((out / "eval.json").read_text())
    report["run_dir"] = str(out)
    return report


def evaluate(
    model: str | os.PathLike[str],
    env: str | None = None,
    protocol: Protocol = "paper",
    *,
    seed: int = 0,
    prefs: int | None = None,
    episodes: int | None = None,
    ref_point: list[float] | None = None,
    options: Mapping[str, Any] | None = None,
    out: str | os.PathLike[str] | None = None,
    plot: str | os.PathLike[str] | None = None,
    threads: int | None = None,
) -> dict[str, Any]:
    """Evaluates a model file (``d3po-train eval``) and returns the full
    report: ``metrics`` (``hv``, ``eu``, sparsity, …), ``front``, every
    preference's ``returns``, the protocol's settings.

    ``protocol``: ``"paper"`` (App. I: 100 energy ω × 5 episodes,
    discounted) or ``"authors"`` (1024 Dirichlet ω × 1 episode,
    undiscounted). ``env`` defaults to the one the model was trained on.
    ``out`` also writes the report as JSON, ``plot`` the front as SVG.
    ``threads``: threads that run the episodes (default: one per core); the
    report does not depend on it.
    """
    with tempfile.TemporaryDirectory(prefix="d3po-eval-") as tmp:
        target = Path(out) if out is not None else Path(tmp) / "eval.json"
        args = ["eval", "--model", str(model), "--protocol", protocol, "--seed", _integer("seed", seed, 0),
                "--out", str(target), "--quiet"]
        if env is not None:
            args += ["--env", env]
        if prefs is not None:
            args += ["--prefs", _integer("prefs", prefs, 1)]
        if episodes is not None:
            args += ["--episodes", _integer("episodes", episodes, 1)]
        if ref_point is not None:
            args += ["--ref-point", ",".join(repr(float(r)) for r in ref_point)]
        if plot is not None:
            args += ["--plot", str(plot)]
        args += _options(options)
        args += _threads(threads)
        with _bridge_python():
            _native.run(args)
        return json.loads(target.read_text())


def _threads(threads: int | None) -> list[str]:
    if threads is None:
        return []
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be a positive integer, not {threads!r}")
    return ["--threads", str(threads)]

"""d3po — D3PO multi-objective reinforcement learning, from Rust.

* :mod:`d3po.metrics` — hypervolume (exact in any dimension, or Monte-Carlo),
  expected utility, sparsity, IGD, the Pareto filter and weight sets, with
  morl-baselines' and pymoo's definitions.
* :class:`d3po.Policy` — a trained ``.d3po`` model: ``act``/``act_batch``/
  ``sample`` with the same code (and bits) as the C library.
* :func:`d3po.train` / :func:`d3po.evaluate` — the Rust trainer and evaluator,
  in this process (the ``d3po-train`` CLI's run directories and reports).
* :mod:`d3po.gym` — an adapter for MO-Gymnasium / morl-baselines style
  evaluation loops.
* ``python -m d3po ARGS`` — the whole ``d3po-train`` command line;
  ``python -m d3po.sweep SPEC.toml`` — grids of runs on Ray.
"""

from typing import Any

from d3po import metrics
from d3po._native import D3poError, __version__
from d3po.policy import Policy
from d3po.run import evaluate, train

# Tracebacks and reprs name it where users import it from.
D3poError.__module__ = "d3po"

__all__ = ["D3poError", "Policy", "__version__", "evaluate", "gym", "metrics", "train"]


def __getattr__(name: str) -> Any:
    # `d3po.gym` without its own import, loaded on first use.
    if name == "gym":
        import importlib

        return importlib.import_module("d3po.gym")
    raise AttributeError(f"module 'd3po' has no attribute {name!r}")

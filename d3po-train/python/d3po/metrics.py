"""Multi-objective metrics, maximisation throughout (as in morl-baselines).

Fronts are ``(n, d)`` array-likes of return vectors, one row per point.
Definitions and names follow morl-baselines' ``performance_indicators`` and
``weights`` (and pymoo where morl-baselines calls it), except that every
function takes the front first. The numbers are those of ``d3po-train
metrics``: the same Rust code.
"""

from __future__ import annotations

import warnings
from typing import Literal, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from d3po import _native

__all__ = [
    "HypervolumeEstimateWarning",
    "cardinality",
    "das_dennis_weights",
    "equally_spaced_weights",
    "expected_utility",
    "hypervolume",
    "hypervolume_details",
    "igd",
    "maximum_utility_loss",
    "pareto_front",
    "pareto_indices",
    "random_weights",
    "sparsity",
]

#: Default exact-work budget of ``method="auto"`` (about a minute of one core
#: on a 2.6 GHz Xeon); above it the Monte-Carlo estimate is used.
DEFAULT_WORK_BUDGET = 2_000_000_000
#: Default Monte-Carlo sample count.
DEFAULT_SAMPLES = 1_000_000


def _front(points: ArrayLike, name: str = "points") -> NDArray[np.float64]:
    a = np.ascontiguousarray(points, dtype=np.float64)
    if a.ndim == 1 and a.size == 0:
        raise ValueError(f"{name} is empty")
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 2-d array (n points × d objectives), not {a.ndim}-d")
    return a


def _vector(v: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.ascontiguousarray(v, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-d array, not {a.ndim}-d")
    return a


class HypervolumeEstimateWarning(UserWarning):
    """``method="auto"`` returned a Monte-Carlo estimate instead of the exact
    value (the exact work budget ran out). The message has the 95 % interval;
    ``hypervolume_details`` has it as ``ci95``."""


class HypervolumeResult(TypedDict, total=False):
    value: float
    exact: bool
    method: str  # "trivial", "sweep2d", "sweep3d", "sweep4d", "wfg" or "monte-carlo"
    points_used: int
    samples: int
    seed: int
    ci95: tuple[float, float]
    reason: str


def _hypervolume(
    points: ArrayLike,
    ref: ArrayLike,
    method: str,
    samples: int,
    seed: int,
    work_budget: int,
    threads: int,
) -> HypervolumeResult:
    pts, r = _front(points), _vector(ref, "ref")
    if pts.shape[1] != r.shape[0] and pts.shape[0] > 0:
        raise ValueError(f"points have {pts.shape[1]} objectives and ref has {r.shape[0]}")
    if threads < 1:
        raise ValueError("threads must be at least 1")
    out: HypervolumeResult = _native.hypervolume_details(pts, r, method, samples, seed, work_budget, threads)
    if method == "auto" and not out["exact"]:
        lo, hi = out["ci95"]
        # stacklevel 3: the caller of hypervolume() / hypervolume_details().
        warnings.warn(
            f"hypervolume: Monte-Carlo estimate {out['value']:.6g}, 95 % interval [{lo:.6g}, {hi:.6g}] "
            f"from {out['samples']} samples ({out['reason']}); method=\"exact\" computes the exact value, "
            "a larger work_budget lets auto try longer",
            HypervolumeEstimateWarning,
            stacklevel=3,
        )
    return out


def hypervolume_details(
    points: ArrayLike,
    ref: ArrayLike,
    method: Literal["auto", "exact", "mc"] = "auto",
    *,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    work_budget: int = DEFAULT_WORK_BUDGET,
    threads: int = 1,
) -> HypervolumeResult:
    """:func:`hypervolume` with how it was computed: ``value``, ``exact``,
    ``method``, ``points_used`` (points beyond ``ref``, non-dominated for
    d ≥ 4), and for Monte-Carlo ``samples``, ``seed``, ``ci95`` (Wilson 95 %
    interval) and ``reason``. Warns as :func:`hypervolume` does."""
    return _hypervolume(points, ref, method, samples, seed, work_budget, threads)


def hypervolume(
    points: ArrayLike,
    ref: ArrayLike,
    method: Literal["auto", "exact", "mc"] = "auto",
    *,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    work_budget: int = DEFAULT_WORK_BUDGET,
    threads: int = 1,
) -> float:
    """Hypervolume dominated by ``points`` and bounded by the reference point
    ``ref`` (maximisation: the volume of ``{x : ref ≤ x ≤ p}`` over p).

    Points not strictly beyond ``ref`` in every objective add nothing.
    ``method``: ``"exact"`` (sweeps up to 4 objectives, WFG above), ``"mc"``
    (a seeded Monte-Carlo estimate from ``samples`` points), or ``"auto"``:
    exact unless its deterministic work count exceeds ``work_budget``, then
    the estimate, with a :class:`HypervolumeEstimateWarning` that gives its
    95 % interval (always exact for d ≤ 3). ``threads`` parallelises WFG
    (5 or more objectives); the value does not depend on it. The GIL is
    released while it runs.

    Same value as pymoo's ``HV(ref_point=-ref)(-points)`` and moocore's
    ``hypervolume(-points, ref=-ref)`` (they minimise).
    """
    return _hypervolume(points, ref, method, samples, seed, work_budget, threads)["value"]


def expected_utility(front: ArrayLike, weights_set: ArrayLike) -> float:
    """Mean over the weights ``w`` of ``max_{v ∈ front} w·v``
    (morl-baselines ``expected_utility``)."""
    return _native.expected_utility(_front(front, "front"), _front(weights_set, "weights_set"))


def maximum_utility_loss(front: ArrayLike, reference_set: ArrayLike, weights_set: ArrayLike) -> float:
    """``max_w (max_{r ∈ reference_set} w·r − max_{v ∈ front} w·v)``
    (morl-baselines ``maximum_utility_loss``)."""
    return _native.maximum_utility_loss(
        _front(front, "front"), _front(reference_set, "reference_set"), _front(weights_set, "weights_set")
    )


def sparsity(front: ArrayLike, form: Literal["morl", "paper"] = "morl") -> float:
    """Sparsity of a front (lower is denser).

    ``form="morl"``: morl-baselines' ``sparsity`` — per objective, the sorted
    values' squared gaps, summed over objectives, divided by ``n − 1``;
    0 for fewer than 2 points. ``form="paper"``: the D3PO paper's App. B
    form — the mean Euclidean distance between consecutive points, ordered
    lexicographically ascending (not squared: in the units of the returns).
    """
    return _native.sparsity_of(_front(front, "front"), form)


def igd(known_front: ArrayLike, current_estimate: ArrayLike) -> float:
    """Inverted generational distance: the mean over the known front of the
    Euclidean distance to the nearest estimated point (pymoo ``IGD``, as
    morl-baselines calls it; no normalisation)."""
    return _native.igd(_front(known_front, "known_front"), _front(current_estimate, "current_estimate"))


def cardinality(front: ArrayLike) -> int:
    """Number of points (morl-baselines ``cardinality``)."""
    return int(_front(front, "front").shape[0])


def pareto_indices(points: ArrayLike) -> NDArray[np.int64]:
    """Indices (ascending) of the non-dominated rows; of identical rows only
    the first is kept."""
    return _native.pareto_indices(_front(points)).astype(np.int64)


def pareto_front(points: ArrayLike) -> NDArray[np.float64]:
    """The non-dominated rows of ``points``, duplicates once, in input order
    (morl-baselines ``filter_pareto_dominated``)."""
    pts = _front(points)
    return pts[pareto_indices(pts)]


def equally_spaced_weights(dim: int, n: int, seed: int = 42) -> NDArray[np.float64]:
    """``n`` weights spread evenly on the simplex by Riesz s-energy
    (morl-baselines ``equally_spaced_weights``, pymoo's ``energy``
    reference directions)."""
    return _native.weight_set("energy", dim, n, seed)


def random_weights(dim: int, n: int = 1, seed: int = 0) -> NDArray[np.float64]:
    """``n`` uniform weights on the simplex (Dirichlet(1); morl-baselines
    ``random_weights`` with ``dist="dirichlet"``), from a ChaCha8 stream
    seeded by ``seed``."""
    return _native.weight_set("dirichlet", dim, n, seed)


def das_dennis_weights(dim: int, partitions: int) -> NDArray[np.float64]:
    """The Das–Dennis simplex lattice, ``C(partitions + dim − 1, dim − 1)``
    weights (pymoo ``get_reference_directions("das-dennis", dim,
    n_partitions=partitions)``)."""
    return _native.weight_set("das-dennis", dim, partitions, 0)

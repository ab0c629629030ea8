"""d3po.metrics against independent references: moocore and pymoo for the
hypervolume (d = 2…9), brute-force NumPy for the rest."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest

from d3po import metrics

moocore = pytest.importorskip("moocore", reason="pip install moocore (in the test requirements)")
pymoo_hv = pytest.importorskip("pymoo.indicators.hv", reason="pip install pymoo (in the test requirements)")


def sphere_front(rng: np.random.Generator, n: int, d: int) -> np.ndarray:
    """Points on the positive unit sphere: mutually non-dominated, the hard
    case for exact hypervolume; some scaled down so others dominate them."""
    p = np.abs(rng.standard_normal((n, d)))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    p[::5] *= 0.7
    return p


# (d, n): up to 9 objectives, sizes moocore finishes in well under a second.
CASES = [(2, 200), (3, 200), (4, 100), (5, 60), (6, 40), (7, 30), (8, 25), (9, 20)]


@pytest.mark.parametrize(("d", "n"), CASES)
def test_hypervolume_equals_moocore_and_pymoo(d: int, n: int) -> None:
    rng = np.random.default_rng(1000 + d)
    pts = sphere_front(rng, n, d)
    ref = -0.1 * rng.random(d)
    ours = metrics.hypervolume(pts, ref, method="exact")
    # Both minimise: negate points and reference.
    theirs = moocore.hypervolume(-pts, ref=-ref)
    ref_pymoo = pymoo_hv.HV(ref_point=-ref)(-pts)
    assert ours == pytest.approx(theirs, rel=1e-12, abs=0)
    assert ours == pytest.approx(ref_pymoo, rel=1e-12, abs=0)
    # "auto" is exact at these sizes and says how.
    details = metrics.hypervolume_details(pts, ref)
    assert details["exact"] and details["value"] == ours
    assert details["method"] == {2: "sweep2d", 3: "sweep3d", 4: "sweep4d"}.get(d, "wfg")


@pytest.mark.parametrize("d", [2, 3, 4, 5])
@pytest.mark.parametrize("n", [10, 100, 500, 1000])
def test_low_dimensional_sweeps_equal_moocore_on_large_fronts(d: int, n: int) -> None:
    # The benchmark's fronts (scripts/bench_python.py): every point
    # non-dominated, reference at the origin; and the same with a fifth of
    # them dominated, duplicates, and a shifted reference.
    rng = np.random.default_rng(d * 1000 + n)
    p = np.abs(rng.standard_normal((n, d)))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    assert metrics.hypervolume(p, np.zeros(d)) == pytest.approx(
        moocore.hypervolume(-p, ref=-np.zeros(d)), rel=1e-12, abs=0
    )
    q = np.vstack([sphere_front(rng, n, d), p[: n // 10]])
    ref = -0.1 * rng.random(d)
    assert metrics.hypervolume(q, ref) == pytest.approx(moocore.hypervolume(-q, ref=-ref), rel=1e-12, abs=0)


def test_auto_warns_when_it_falls_back_to_monte_carlo() -> None:
    pts = sphere_front(np.random.default_rng(8), 60, 6)
    with pytest.warns(metrics.HypervolumeEstimateWarning, match=r"95 % interval \[.*\].*budget") as caught:
        value = metrics.hypervolume(pts, np.zeros(6), work_budget=10, samples=20_000)
    # The warning points at the caller, not at d3po's own code.
    assert caught[0].filename == __file__
    details = metrics.hypervolume_details(pts, np.zeros(6), method="mc", samples=20_000)
    assert details["value"] == value
    lo, hi = details["ci95"]
    assert f"[{lo:.6g}, {hi:.6g}]" in str(caught[0].message)
    # Asked-for estimates and exact values do not warn.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        metrics.hypervolume(pts, np.zeros(6), method="mc", samples=1000)
        metrics.hypervolume(pts, np.zeros(6))


def test_hypervolume_of_known_boxes() -> None:
    # Closed form: union of two boxes [0,2]x[0,1] and [0,1]x[0,2] = 3.
    assert metrics.hypervolume([[2, 1], [1, 2]], [0, 0]) == 3.0
    # A point not beyond the reference adds nothing; an empty front is 0.
    assert metrics.hypervolume([[2, 1], [-1, 5]], [0, 0]) == 2.0
    assert metrics.hypervolume(np.zeros((0, 3)), [0, 0, 0]) == 0.0


def test_monte_carlo_interval_holds_the_exact_value() -> None:
    rng = np.random.default_rng(7)
    pts = sphere_front(rng, 50, 5)
    exact = metrics.hypervolume(pts, np.zeros(5), method="exact")
    mc = metrics.hypervolume_details(pts, np.zeros(5), method="mc", samples=400_000, seed=3)
    assert not mc["exact"] and mc["samples"] == 400_000
    lo, hi = mc["ci95"]
    assert lo <= exact <= hi
    # Seeded: the same seed gives the same estimate, another seed another.
    again = metrics.hypervolume(pts, np.zeros(5), method="mc", samples=400_000, seed=3)
    other = metrics.hypervolume(pts, np.zeros(5), method="mc", samples=400_000, seed=4)
    assert again == mc["value"] and other != mc["value"]


def test_bad_inputs_raise_value_errors_naming_the_problem() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        metrics.hypervolume([[1.0, np.nan]], [0, 0])
    with pytest.raises(ValueError, match="objectives"):
        metrics.hypervolume([[1.0, 2.0]], [0, 0, 0])
    with pytest.raises(ValueError, match="method"):
        metrics.hypervolume([[1.0, 2.0]], [0, 0], method="fast")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="2-d"):
        metrics.expected_utility([1.0, 2.0], [[0.5, 0.5]])


def brute_non_dominated(p: np.ndarray) -> list[int]:
    keep = []
    for i in range(len(p)):
        dominated = any(np.all(p[j] >= p[i]) and np.any(p[j] > p[i]) for j in range(len(p)))
        duplicate = any(np.array_equal(p[j], p[i]) for j in range(i))
        if not dominated and not duplicate:
            keep.append(i)
    return keep


def test_pareto_front_equals_brute_force_with_ties() -> None:
    rng = np.random.default_rng(5)
    for d in (2, 3, 5):
        p = rng.integers(0, 4, size=(120, d)).astype(float)  # many ties and duplicates
        assert metrics.pareto_indices(p).tolist() == brute_non_dominated(p)
        np.testing.assert_array_equal(metrics.pareto_front(p), p[brute_non_dominated(p)])


def test_utility_metrics_equal_their_definitions() -> None:
    rng = np.random.default_rng(9)
    front, ref_front = rng.random((30, 3)), rng.random((20, 3))
    w = metrics.random_weights(3, 50, seed=2)
    best = (front @ w.T).max(axis=0)
    assert metrics.expected_utility(front, w) == pytest.approx(best.mean(), rel=1e-12)
    loss = ((ref_front @ w.T).max(axis=0) - best).max()
    assert metrics.maximum_utility_loss(front, ref_front, w) == pytest.approx(loss, rel=1e-12)
    dist = np.linalg.norm(ref_front[:, None, :] - front[None, :, :], axis=2).min(axis=1).mean()
    assert metrics.igd(ref_front, front) == pytest.approx(dist, rel=1e-12)
    assert metrics.cardinality(front) == 30


def test_sparsity_both_forms_equal_their_definitions() -> None:
    rng = np.random.default_rng(11)
    f = rng.random((15, 3))
    # morl-baselines: per objective, squared gaps of the sorted values, / (n - 1).
    morl = sum(np.sum(np.diff(np.sort(f[:, j])) ** 2) for j in range(3)) / (len(f) - 1)
    assert metrics.sparsity(f) == pytest.approx(morl, rel=1e-12)
    # App. B: mean Euclidean step between lexicographically sorted points.
    order = np.lexsort(f.T[::-1])
    paper = np.linalg.norm(np.diff(f[order], axis=0), axis=1).sum() / (len(f) - 1)
    assert metrics.sparsity(f, form="paper") == pytest.approx(paper, rel=1e-12)
    assert metrics.sparsity([[1.0, 2.0]]) == 0.0


def test_weight_sets_lie_on_the_simplex_and_das_dennis_equals_pymoo() -> None:
    from pymoo.util.ref_dirs import get_reference_directions

    for d, n in ((2, 7), (3, 15), (6, 40)):
        for w in (metrics.equally_spaced_weights(d, n), metrics.random_weights(d, n, seed=1)):
            assert w.shape == (n, d)
            assert np.all(w >= 0) and np.allclose(w.sum(axis=1), 1.0)
    np.testing.assert_array_equal(metrics.random_weights(3, 4, seed=8), metrics.random_weights(3, 4, seed=8))
    for d, parts in ((3, 4), (5, 3)):
        ours = {tuple(np.round(r, 12)) for r in metrics.das_dennis_weights(d, parts)}
        theirs = {tuple(np.round(r, 12)) for r in get_reference_directions("das-dennis", d, n_partitions=parts)}
        assert ours == theirs
        assert len(ours) == len(list(itertools.combinations(range(parts + d - 1), d - 1)))

#!/usr/bin/env python3
"""Side-by-side timings for the Python package (docs/BENCHMARKS.md §12):

1. hypervolume of the same fronts by d3po.metrics and moocore (and pymoo
   with --pymoo), d = 2…9 × n = 10, 100, 500, 1000, values compared; each
   call of the others in a child process with a time limit;
2. Policy.act_batch against a NumPy float32 implementation of the same
   network (building-9d's shape: 29 observations + 9 ω → 64 → 64 → 23),
   and one-observation act against the same in NumPy.

    .venv-package/bin/python scripts/bench_python.py [--limit SECONDS] [--quick]
        [--pymoo] [--dims 2,3,…] [--sizes 10,100,…] [--no-policy]

Timing: each call is repeated in batches until a batch takes ≥ 50 ms (or
once, for calls that take longer), and the best of five batches counts; the
same for every library, ours in this process, the others in a child.

Needs the package installed (pip install d3po-train/python) with moocore and
pymoo (d3po-train/python/requirements-test.txt). Single-threaded throughout
(NumPy's BLAS is limited to one thread before it loads).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import tempfile
import time
from pathlib import Path

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import numpy as np  # noqa: E402

import d3po  # noqa: E402
from d3po import metrics  # noqa: E402


def sphere_front(n: int, d: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    p = np.abs(rng.standard_normal((n, d)))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def best_of(fn) -> tuple[float, object]:
    """Seconds per call (best of five batches) and the last value."""
    k, value = 1, None
    while True:
        t = time.perf_counter()
        for _ in range(k):
            value = fn()
        elapsed = time.perf_counter() - t
        if elapsed >= 0.05 or k >= 1 << 20:
            break
        k *= 4
    best = elapsed / k
    for _ in range(4 if elapsed < 2 else 0):
        t = time.perf_counter()
        for _ in range(k):
            value = fn()
        best = min(best, (time.perf_counter() - t) / k)
    return best, value


def _other(name: str, pts: np.ndarray, ref: np.ndarray, q: mp.Queue) -> None:
    if name == "moocore":
        import moocore

        fn = lambda: moocore.hypervolume(-pts, ref=-ref)  # noqa: E731  (minimises)
    else:
        from pymoo.indicators.hv import HV

        fn = lambda: HV(ref_point=-ref)(-pts)  # noqa: E731
    q.put(best_of(fn))


def timed_other(name: str, pts: np.ndarray, ref: np.ndarray, limit: float) -> tuple[float | None, float | None]:
    q: mp.Queue = mp.Queue()
    p = mp.Process(target=_other, args=(name, pts, ref, q))
    p.start()
    p.join(limit)
    if p.is_alive():
        p.kill()
        p.join()
        return None, None
    return q.get()


def fmt(t: float | None, limit: float) -> str:
    if t is None:
        return f"> {limit:.0f} s"
    return f"{t * 1e3:.3g} ms" if t < 1 else f"{t:.3g} s"


def hypervolume_table(limit: float, dims: list[int], sizes: list[int], pymoo: bool) -> None:
    cols = "| d | n | d3po | moocore 0.3.2 |" + (" pymoo 0.6.2 |" if pymoo else "") + " moocore / d3po | max rel. diff |"
    print(cols)
    print("|---" * (cols.count("|") - 1) + "|")
    for d in dims:
        for n in sizes:
            pts, ref = sphere_front(n, d, seed=d * 1000 + n), np.zeros(d)
            ours_t, ours = best_of(lambda: metrics.hypervolume(pts, ref, method="exact"))
            moo_t, moo = timed_other("moocore", pts, ref, limit)
            # pymoo 0.6.2 calls moocore's C code: no point waiting twice.
            pym_t, pym = timed_other("pymoo", pts, ref, limit) if pymoo and moo_t is not None else (None, None)
            diffs = [abs(v - ours) / ours for v in (moo, pym) if v is not None]
            ratio = f"{moo_t / ours_t:.3g}×" if moo_t is not None else f"> {limit / ours_t:.3g}×"
            row = f"| {d} | {n} | {fmt(ours_t, limit)} | {fmt(moo_t, limit)} |"
            if pymoo:
                row += f" {fmt(pym_t, limit)} |"
            row += f" {ratio} | {max(diffs):.1e} |" if diffs else f" {ratio} | – |"
            print(row, flush=True)


def numpy_actor(params: dict):
    """The same network in NumPy float32: normalise, clip, concat ω/Σω, tanh
    layers, clip into the bounds."""
    mean, inv = params["obs_mean"], 1 / np.sqrt(params["obs_var"] + params["obs_epsilon"])
    clip = params["obs_clip"]
    layers = [(w.astype(np.float32), b.astype(np.float32)) for w, b in params["layers"]]
    low, high = params["action_low"], params["action_high"]

    def act(obs: np.ndarray, omega: np.ndarray) -> np.ndarray:
        x = np.clip((obs - mean) * inv, -clip, clip)
        h = np.concatenate([x, omega / omega.sum(axis=-1, keepdims=True)], axis=-1)
        for k, (w, b) in enumerate(layers):
            h = h @ w + b
            if k < len(layers) - 1:
                h = np.tanh(h)
        return np.clip(h, low, high)

    return act


def policy_table(quick: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = d3po.train("building-9d", 4096, seed=0, out=Path(tmp) / "run", quiet=True, eval_every=0)
        policy = d3po.Policy.load(Path(run["run_dir"]) / "model.d3po")
    params = policy.parameters()
    assert [w.shape for w, _ in params["layers"]] == [(38, 64), (64, 64), (64, 23)]
    ref = numpy_actor(params)
    rng = np.random.default_rng(0)
    print("| call | batch N | d3po | NumPy | NumPy / d3po | max abs diff |")
    print("|---|---|---|---|---|---|")
    for n in (1, 32, 1024) if quick else (1, 32, 1024, 65536):
        obs = rng.normal(0, 1, (n, 29)).astype(np.float32)
        omega = rng.random((n, 9)).astype(np.float32)
        reps = max(3, 20000 // n)
        ours_t, a = best_of(lambda: [policy.act_batch(obs, omega) for _ in range(reps)][-1])
        np_t, b = best_of(lambda: [ref(obs, omega) for _ in range(reps)][-1])
        print(
            f"| act_batch | {n} | {ours_t / reps / n * 1e6:.3g} µs/obs | {np_t / reps / n * 1e6:.3g} µs/obs | "
            f"{np_t / ours_t:.3g}× | {np.abs(a - b).max():.1e} |",
            flush=True,
        )
    o1, w1 = obs[0], omega[0]
    reps = 20000
    ours_t, _ = best_of(lambda: [policy.act(o1, w1) for _ in range(reps)])
    np_t, _ = best_of(lambda: [ref(o1[None], w1[None])[0] for _ in range(reps)])
    print(f"| act (one obs) | 1 | {ours_t / reps * 1e6:.3g} µs | {np_t / reps * 1e6:.3g} µs | {np_t / ours_t:.3g}× | |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--limit", type=float, default=120.0, help="seconds allowed per moocore/pymoo call (default 120)")
    ap.add_argument("--quick", action="store_true", help="small cases only (a smoke run)")
    ap.add_argument("--pymoo", action="store_true", help="also time pymoo's HV (it calls moocore's code)")
    ap.add_argument("--dims", default="2,3,4,5,6,7,8,9", help="objectives, comma-separated (default 2,…,9)")
    ap.add_argument("--sizes", default="10,100,500,1000", help="front sizes, comma-separated")
    ap.add_argument("--no-policy", action="store_true", help="skip the policy table")
    args = ap.parse_args()
    dims = [int(x) for x in args.dims.split(",")]
    sizes = [int(x) for x in args.sizes.split(",")]
    if args.quick:
        dims, sizes = [2, 3, 4, 6], [10, 100]
    print(f"d3po {d3po.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}, {os.cpu_count()} CPUs\n")
    hypervolume_table(args.limit, dims, sizes, args.pymoo)
    if not args.no_policy:
        print()
        policy_table(args.quick)


if __name__ == "__main__":
    main()

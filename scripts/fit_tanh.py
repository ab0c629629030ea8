#!/usr/bin/env python3
"""Fit the rational tanh used by d3po-infer (d3po-infer/src/policy/tanh.rs).

tanh(x) ~= x * P(x^2) / Q(x^2), P of degree 3 and Q of degree 4 in x^2 with
Q(0) = 1, on [0, CLAMP] (odd symmetry covers the negative half).

Method: Lawson's iteratively reweighted least squares on the linearised
residual  x*P(x^2) - tanh(x)*Q(x^2), divided by the current Q so that the
weights approximate the true relative residual; the weights are multiplied by
|error| each round, which drives the solution towards the minimax fit.

Prints the coefficients and the max absolute error of the f32 evaluation
(same Horner order as the Rust code) over [-12, 12].

    python3 -m venv /tmp/fitvenv && /tmp/fitvenv/bin/pip install numpy
    /tmp/fitvenv/bin/python scripts/fit_tanh.py
"""

import numpy as np

CLAMP = 8.2
NP, NQ = 4, 4  # P: x^1,x^3,x^5,x^7 ; Q: x^2..x^8 (constant term fixed to 1)


def design(x, t, q_now):
    x2 = x * x
    cols = [x * x2**k for k in range(NP)] + [-t * x2 ** (k + 1) for k in range(NQ)]
    return np.stack(cols, axis=1) / q_now[:, None]


def q_of(x, qc):
    x2 = x * x
    return 1.0 + sum(c * x2 ** (k + 1) for k, c in enumerate(qc))


def fit(iterations=60):
    # Chebyshev-like spacing: denser near 0 and near the clamp.
    x = CLAMP * (1 - np.cos(np.linspace(0, np.pi, 20001))) / 2
    t = np.tanh(x)
    w = np.ones_like(x)
    qc = np.zeros(NQ)
    coef = None
    for _ in range(iterations):
        a = design(x, t, q_of(x, qc))
        rhs = t / q_of(x, qc)
        sw = np.sqrt(w)
        coef, *_ = np.linalg.lstsq(a * sw[:, None], rhs * sw, rcond=None)
        qc = coef[NP:]
        err = np.abs(eval_f64(x, coef) - t)
        w = w * (err + 1e-18)
        w /= w.sum()
    return coef


def eval_f64(x, coef):
    p, q = coef[:NP], coef[NP:]
    x2 = x * x
    pn = x * (p[0] + x2 * (p[1] + x2 * (p[2] + x2 * p[3])))
    qn = 1.0 + x2 * (q[0] + x2 * (q[1] + x2 * (q[2] + x2 * q[3])))
    return pn / qn


def eval_f32(x, coef):
    c = coef.astype(np.float32)
    x = np.clip(x.astype(np.float32), np.float32(-CLAMP), np.float32(CLAMP))
    x2 = x * x
    pn = x * (c[0] + x2 * (c[1] + x2 * (c[2] + x2 * c[3])))
    qn = np.float32(1) + x2 * (c[4] + x2 * (c[5] + x2 * (c[6] + x2 * c[7])))
    return np.clip(pn / qn, np.float32(-1), np.float32(1))


def main():
    coef = fit()
    names = ["P1", "P3", "P5", "P7", "Q2", "Q4", "Q6", "Q8"]
    for n, c in zip(names, coef):
        print(f"const {n}: f32 = {c:.9e};")
    grid = np.linspace(-12, 12, 4_000_001)
    ref = np.tanh(grid.astype(np.float32).astype(np.float64))
    worst = np.max(np.abs(eval_f32(grid, coef).astype(np.float64) - ref))
    print(f"max |error| in f32 over [-12, 12]: {worst:.3e}")
    print(f"|tanh({CLAMP}) - 1| = {1 - np.tanh(CLAMP):.3e}")


if __name__ == "__main__":
    main()

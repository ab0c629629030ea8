"""Statistics across a cell's seeds: mean, sample std, percentile bootstrap of the mean.

Pure Python (the numbers are a handful of seeds), deterministic: the
bootstrap draws from its own `random.Random(seed)`, so the same values give
the same interval on every machine and every rerun of the aggregation.
"""

from __future__ import annotations

import math
import random

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95


def mean(xs: list[float]) -> float:
    return math.fsum(xs) / len(xs)


def sample_std(xs: list[float]) -> float | None:
    """Standard deviation with ddof = 1 (Bessel); undefined (None) for one value."""
    if len(xs) < 2:
        return None
    m = mean(xs)
    return math.sqrt(math.fsum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def percentile(sorted_xs: list[float], q: float) -> float:
    """The q-quantile (0 ≤ q ≤ 1) with linear interpolation between order
    statistics (NumPy's default, Hyndman & Fan type 7)."""
    h = (len(sorted_xs) - 1) * q
    lo = math.floor(h)
    hi = min(lo + 1, len(sorted_xs) - 1)
    return sorted_xs[lo] + (h - lo) * (sorted_xs[hi] - sorted_xs[lo])


def bootstrap_mean_interval(xs: list[float], resamples: int = BOOTSTRAP_RESAMPLES,
                            seed: int = BOOTSTRAP_SEED, confidence: float = CONFIDENCE):
    """Percentile bootstrap interval of the mean: resample the values with
    replacement `resamples` times, take the (1 ± confidence)/2 quantiles of
    the resampled means. None for fewer than two values (every resample is
    the one value: no interval worth the name)."""
    n = len(xs)
    if n < 2:
        return None
    rng = random.Random(seed)
    means = sorted(math.fsum(xs[rng.randrange(n)] for _ in range(n)) / n for _ in range(resamples))
    alpha = (1.0 - confidence) / 2.0
    return percentile(means, alpha), percentile(means, 1.0 - alpha)

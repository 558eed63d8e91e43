"""Across-seed statistics: mean, sample standard deviation and the 95 % Student-t confidence interval."""

from __future__ import annotations

import math


def summarize(values: list[float]) -> dict[str, float]:
    """n, mean, sample std and the half-width of the 95 % confidence interval of the mean
    (t_{0.975, n-1} s / sqrt(n), the quantile from ``scipy.stats.t``; NaN below two values)."""
    from scipy import stats  # imported on use: ``ris-report --help`` stays instant

    n = len(values)
    mean = sum(values) / n if n else math.nan
    if n < 2:
        return {"n": n, "mean": mean, "std": math.nan, "ci95": math.nan}
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return {"n": n, "mean": mean, "std": std, "ci95": float(stats.t.ppf(0.975, n - 1)) * std / math.sqrt(n)}

"""Across-seed statistics: mean, sample standard deviation and the 95 % Student-t confidence
interval; Welch's t-test of a difference of means."""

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


def welch(a: dict[str, float], b: dict[str, float]) -> dict[str, float]:
    """Welch's two-sided t-test of mean(a) - mean(b) (unequal variances, Welch-Satterthwaite
    degrees of freedom) from the two sides' `summarize` (n, mean, std), so a written table tests
    as its runs would: the difference, its 95 % interval and the p-value (NaN with fewer than two
    values on a side, or no spread on both)."""
    from scipy import stats

    diff = a["mean"] - b["mean"]
    nan = {"diff": diff, "low": math.nan, "high": math.nan, "p": math.nan, "df": math.nan}
    if a["n"] < 2 or b["n"] < 2:
        return nan
    va, vb = a["std"] ** 2 / a["n"], b["std"] ** 2 / b["n"]
    if va + vb == 0:
        return nan
    df = (va + vb) ** 2 / (va**2 / (a["n"] - 1) + vb**2 / (b["n"] - 1))
    se = math.sqrt(va + vb)
    half = float(stats.t.ppf(0.975, df)) * se
    p = 2 * float(stats.t.sf(abs(diff) / se, df))
    return {"diff": diff, "low": diff - half, "high": diff + half, "p": p, "df": df}

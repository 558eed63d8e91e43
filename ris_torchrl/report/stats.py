"""Across-seed statistics: mean, sample standard deviation and the 95 % Student-t confidence interval."""

from __future__ import annotations

import functools
import math


@functools.lru_cache
def t_quantile(p: float, df: int) -> float:
    """The p-quantile (0.5 < p < 1) of Student's t with ``df`` >= 1 degrees of freedom, by bisection
    on its CDF (the density integrated from 0 by Simpson's rule); cached per (p, df)."""
    if not 0.5 < p < 1.0:
        raise ValueError(f"p={p} is invalid: allowed 0.5 < p < 1")
    if df < 1:
        raise ValueError(f"df={df} is invalid: allowed df >= 1")
    log_norm = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def density(x: float) -> float:
        return math.exp(log_norm - (df + 1) / 2 * math.log1p(x * x / df))

    def cdf(x: float, steps: int = 2000) -> float:
        h = x / steps
        inner = sum((4 if k % 2 else 2) * density(k * h) for k in range(1, steps))
        return 0.5 + h / 3 * (density(0.0) + inner + density(x))

    low, high = 0.0, 1.0
    while cdf(high) < p:
        low, high = high, 2 * high
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if cdf(middle) < p else (low, middle)
    return 0.5 * (low + high)


def summarize(values: list[float]) -> dict[str, float]:
    """n, mean, sample std and the half-width of the 95 % confidence interval of the mean
    (t_{0.975, n-1} s / sqrt(n); NaN below two values)."""
    n = len(values)
    mean = sum(values) / n if n else math.nan
    if n < 2:
        return {"n": n, "mean": mean, "std": math.nan, "ci95": math.nan}
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return {"n": n, "mean": mean, "std": std, "ci95": t_quantile(0.975, n - 1) * std / math.sqrt(n)}

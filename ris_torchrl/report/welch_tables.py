"""Tests tables: Welch's t-test of each group of runs against a reference group, per metric
(``tests.csv``, ``tests.md``)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from .stats import welch
from .tables import SUMMARY_COLUMNS, format_value, markdown_table, write_markdown


def welch_rows(summaries: dict[tuple, dict[str, dict]], keys: list[str], reference: dict[str, str]) -> list[dict]:
    """Welch's t-test of each group against its reference group, for each metric: the group with
    the ``reference`` values (key -> value) in place of its own and its other keys unchanged;
    ``summaries`` from `group_summaries` or `table_summaries`."""
    index = {tuple(format_value(v) for v in group): group for group in summaries}
    rows = []
    for group, metrics in summaries.items():
        wanted = tuple(reference.get(k, format_value(v)) for k, v in zip(keys, group))
        other = index.get(wanted)
        if other is None or other == group:
            continue
        for metric, values in metrics.items():
            baseline = summaries[other][metric]
            against = {"reference": ", ".join(map(format_value, other)), "metric": metric}
            counts = {"n": values["n"], "n_reference": baseline["n"]}
            rows.append({**dict(zip(keys, group)), **against, **counts, **welch(values, baseline)})
    return rows


def write_tests(rows: list[dict], keys: list[str], reference: dict[str, str], out: Path, note: str = "") -> None:
    """``tests.csv`` (all numbers) and ``tests.md``: per group and metric, the difference of means
    from the reference group, its 95 % interval (Welch) and the two-sided p-value; then ``note``."""
    out.mkdir(parents=True, exist_ok=True)
    header = [*keys, "reference", "metric", "n", "n_reference", "diff", "low", "high", "p", "df"]
    with (out / "tests.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, header)
        writer.writeheader()
        writer.writerows(rows)
    digits = {metric: d for metric, (_, d) in SUMMARY_COLUMNS.items()}

    def interval(row: dict) -> list[str]:
        if math.isnan(row["p"]):  # no spread on either side (deterministic methods), or a single seed
            return ["-", "-"]
        d = digits[row["metric"]]
        return [f"[{row['low']:.{d}f}, {row['high']:.{d}f}]", f"{row['p']:.2g}"]

    table = [
        [
            *(format_value(row[k]) for k in keys),
            row["metric"],
            f"{row['diff']:+.{digits[row['metric']]}f}",
            *interval(row),
        ]
        for row in rows
    ]
    named = ", ".join(f"{k}={v}" for k, v in reference.items())
    lines = markdown_table([*keys, "metric", "difference", "95 % interval", "p"], table)
    legend = (
        f"Each group against the group with {named} (its other values the same): Welch's two-sided t-test across "
        "seeds (unequal variances), difference of the means with its 95 % interval; - where neither side varies "
        "across seeds (or one has a single seed): the difference is exact, or untested."
    )
    lines += ["", legend]
    write_markdown(out / "tests.md", lines, note)

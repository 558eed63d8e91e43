"""The held-out table of ``+experiment=generalize`` (``report.figures: [heldout]``): per test
scenario, the policies' zero-shot returns over seeds (``test.json`` of each run) against Greedy's on
the same scenario, paired per seed, and the return of a specialist (a run of any other sweep given
to ``ris-report`` whose env is that scenario's, e.g. ``+experiment=specialists``); then the
paired statistics over the held-out layouts."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from ..envs import SystemConfig
from ..scenarios import HELD_OUT, SUITE, TEST_NAME, test_parts, test_set, with_overrides
from .runs import Run
from .stats import summarize
from .tables import markdown_table, mean_cell, write_markdown


def _system(config) -> SystemConfig:
    """The system a run's env describes, the settings added after the run at their defaults (so
    a specialist written before a setting existed matches the scenario it ran)."""
    return SystemConfig.from_config(config.env)


def heldout_rows(runs: list[Run]) -> list[dict]:
    """One row per test scenario: n (seeds), the policy's return, AoI and energy (mean and 95 %
    CI), Greedy's, the paired difference of returns (policy - Greedy, per seed), and the
    specialist's return (mean over its seeds; NaN where none was given)."""
    tested = [run for run in runs if (run.directory / TEST_NAME).is_file()]
    if not tested:
        return []
    scenarios, parts = test_set(tested[0].config), test_parts(tested[0].config)
    results = [json.loads((run.directory / TEST_NAME).read_text()) for run in tested]
    others = [(_system(run.config), run.summary["return"]) for run in runs if run not in tested]
    rows = []
    for name, overrides in scenarios.items():
        found = [result[name] for result in results if name in result]
        system = _system(with_overrides(tested[0].config, overrides))
        specialists = [value for other, value in others if other == system]
        row = {"scenario": name, "part": parts[name], "held_out_layout": parts[name] == HELD_OUT, "n": len(found)}
        for who in ("policy", "greedy"):
            for key in ("return", "aoi", "energy_per_slot"):
                stats = summarize([entry[who][key] for entry in found])
                row[f"{who}_{key}_mean"], row[f"{who}_{key}_ci95"] = stats["mean"], stats["ci95"]
        difference = summarize([entry["policy"]["return"] - entry["greedy"]["return"] for entry in found])
        row["difference_mean"], row["difference_ci95"] = difference["mean"], difference["ci95"]
        row["specialist_return"] = sum(specialists) / len(specialists) if specialists else math.nan
        row["specialists"] = len(specialists)
        rows.append(row)
    return rows


def layout_statistics(rows: list[dict], part: str = HELD_OUT) -> dict:
    """Over the scenarios of one ``part`` of the test set (`ris_torchrl.scenarios.test_parts`: the
    held-out layouts by default, or a shifted set): the mean returns, the paired difference of the
    per-scenario means (95 % CI over the scenarios, Student t) with its two-sided p-value, and the
    scenarios where the policy's mean beats Greedy's."""
    from scipy import stats

    layouts = [row for row in rows if row["part"] == part]
    differences = [row["difference_mean"] for row in layouts]
    paired = summarize(differences)
    p = float(stats.ttest_1samp(differences, 0.0).pvalue) if len(differences) > 1 else math.nan
    return {
        "layouts": len(layouts),
        "policy_return": summarize([row["policy_return_mean"] for row in layouts])["mean"],
        "greedy_return": summarize([row["greedy_return_mean"] for row in layouts])["mean"],
        "difference_mean": paired["mean"],
        "difference_ci95": paired["ci95"],
        "p_value": p,
        "wins": sum(d > 0 for d in differences),
    }


HELDOUT_COLUMNS = [  # the columns of heldout.md
    "scenario",
    "seeds",
    "return",
    "Greedy's return",
    "difference",
    "specialist's return",
    "AoI",
    "Greedy's AoI",
    "energy (J/slot)",
    "Greedy's energy",
]


def write_heldout(rows: list[dict], out: Path, note: str = "") -> None:
    """``heldout.csv`` (every number) and ``heldout.md`` (the table, then the layouts' paired
    statistics, then ``note``)."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / "heldout.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    table = [
        [
            row["scenario"],
            str(row["n"]),
            mean_cell(row["policy_return_mean"], row["policy_return_ci95"], 0),
            f"{row['greedy_return_mean']:.0f}",
            mean_cell(row["difference_mean"], row["difference_ci95"], 0),
            "" if math.isnan(row["specialist_return"]) else f"{row['specialist_return']:.0f}",
            mean_cell(row["policy_aoi_mean"], row["policy_aoi_ci95"], 2),
            f"{row['greedy_aoi_mean']:.2f}",
            mean_cell(row["policy_energy_per_slot_mean"], row["policy_energy_per_slot_ci95"], 1),
            f"{row['greedy_energy_per_slot_mean']:.1f}",
        ]
        for row in rows
    ]
    summary = layout_statistics(rows)
    lines = markdown_table(HELDOUT_COLUMNS, table) + [
        "",
        "Zero-shot evaluation of each seed's returned policy (mean ± 95 % confidence half-width across "
        "seeds, Student t); difference: the policy's return minus Greedy's on the same episodes, per seed.",
    ]
    shifted = {part: layout_statistics(rows, part) for part in dict.fromkeys(r["part"] for r in rows)}
    shifted = {part: stats for part, stats in shifted.items() if part not in (HELD_OUT, SUITE)}
    for part, stats in {HELD_OUT: summary, **shifted}.items():
        if stats["layouts"]:
            lines += [
                "",
                f"Over the {stats['layouts']} {part}: mean return {stats['policy_return']:.1f} against "
                f"Greedy's {stats['greedy_return']:.1f}; paired difference of the per-scenario means "
                f"{mean_cell(stats['difference_mean'], stats['difference_ci95'], 1)} (95 % interval over them, "
                f"Student t; p = {stats['p_value']:.2g}); above Greedy on {stats['wins']} of {stats['layouts']}.",
            ]
    write_markdown(out / "heldout.md", lines, note)
    (out / "heldout.json").write_text(json.dumps({**summary, **({"shifted": shifted} if shifted else {})}, indent=2))

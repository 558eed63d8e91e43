"""The gap table of ``+experiment=gap`` (``report.figures: [gap]``): on every test scenario, each
method's mean return over its runs (``test.json``), its gap to the best-known return (the best
mean of every method given to ``ris-report``), its AoI over the scenario's AoI lower bound
(`ris_torchrl.bounds`) and its decision time; then the means over the held-out layouts, the suite
and each shifted test set."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from omegaconf import OmegaConf

from ..bounds import aoi_lower_bound
from ..policies.rollout import HEURISTIC_BASES
from ..scenarios import HELD_OUT, SUITE, TEST_NAME, test_parts, test_systems
from .runs import Run
from .tables import markdown_table, write_markdown

KEYS = ("return", "aoi", "energy_per_slot", "decision_ms")  # a method's means per scenario
GAP_COLUMNS = [
    "method",
    "runs",
    "held-out layouts: mean gap (%)",
    "worst gap (%)",
    "best-known on",
    "AoI / bound",
    "suite: mean gap (%)",
    "decision (ms)",
]


def method_name(run: Run) -> str:
    """The method a run stands for: ``algo.name``; a planner's with its base and budget (a trained
    base by its run's ``algo.name``, so the seeds of one base share a row; by its sweep's directory
    where the run is gone); an ensemble of trained bases by their count and names; a run trained on
    its one test layout with its start and budget, so that the runs of every layout share a row."""
    algo = run.config.algo
    if trains_on_its_test_layout(run.config):
        budget = f"{run.config.trainer.generations} generations on each test layout"
        if algo.get("init_from"):
            return f"{base_name(str(algo.init_from))} fine-tuned {budget}"
        return f"{algo.name} trained {budget}"
    if "base" not in algo:
        return str(algo.name)
    if OmegaConf.is_list(algo.base):
        names = dict.fromkeys(base_name(str(base)) for base in algo.base)
        return f"{algo.name} over {len(algo.base)} runs ({', '.join(names)})"
    budget = f" (horizon {algo.horizon}, {algo.samples} samples)" if "horizon" in algo else ""
    return f"{algo.name} over {base_name(str(algo.base))}{budget}"


def trains_on_its_test_layout(cfg) -> bool:
    """A run trained on one fixed layout that is its test set's only one (``+experiment=gap_tuned``)."""
    test, env = cfg.get("test"), cfg.get("env", {})
    one_layout = test is not None and test.get("layouts") == 1 and not test.get("scenarios")
    return one_layout and env.get("resample_layout") is False and test.first_layout == env.get("layout_seed")


def base_name(base: str) -> str:
    """A base by name: a heuristic's own, a trained run's ``algo.name``, or where the run is no
    longer on this machine its sweep's directory."""
    config = Path(base) / "config.yaml"
    if config.is_file():
        return str(OmegaConf.load(config).algo.name)
    return base if base in HEURISTIC_BASES else f"the runs of {Path(base).parent.name}"


def gap_rows(runs: list[Run]) -> list[dict]:
    """One row per (test scenario, method): the method's mean return, AoI and decision time over
    its runs, the best-known return of the scenario, the gap in % of it, the AoI over the bound."""
    tested = [run for run in runs if (run.directory / TEST_NAME).is_file()]
    if not tested:
        return []
    parts, systems, by_method, seen = {}, {}, {}, set()
    for run in tested:  # the scenarios of every run's test set, in the order first met
        by_method.setdefault(method_name(run), []).append(json.loads((run.directory / TEST_NAME).read_text()))
        key = OmegaConf.to_yaml(OmegaConf.masked_copy(run.config, ["env", "test"]))
        if key not in seen:
            seen.add(key)
            for name, part in test_parts(run.config).items():
                parts.setdefault(name, part)
            for name, system in test_systems(run.config).items():
                systems.setdefault(name, system)
    rows = []
    for scenario, system in systems.items():
        bound = aoi_lower_bound(system)
        entries = {}
        for name, results in by_method.items():
            found = [result[scenario]["policy"] for result in results if scenario in result]
            if found:
                entries[name] = {key: mean([entry.get(key, math.nan) for entry in found]) for key in KEYS}
                entries[name]["runs"] = len(found)
        best = max(entry["return"] for entry in entries.values())
        for name, entry in entries.items():
            gap = 100.0 * (best - entry["return"]) / abs(best)
            rows.append(
                {"scenario": scenario, "part": parts[scenario], "method": name, **entry}
                | {
                    "best_known_return": best,
                    "gap_percent": gap,
                    "aoi_bound": bound,
                    "aoi_over_bound": entry["aoi"] / bound,
                }
            )
    return rows


def mean(values: list[float]) -> float:
    return sum(values) / len(values) if values else math.nan


def shifted_parts(rows: list[dict]) -> list[str]:
    """The shifted test sets among ``rows``' parts, in their order."""
    return list(dict.fromkeys(row["part"] for row in rows if row["part"] not in (HELD_OUT, SUITE)))


def method_summaries(rows: list[dict]) -> list[dict]:
    """Per method, best first (by its mean gap over the held-out layouts): the mean and worst gap
    over the held-out layouts, the layouts where it holds the best-known return, the mean AoI over
    the bound there, the mean gap over the suite's scenarios and over each shifted test set
    (``shifted_gap_percent``: set -> gap), and the mean decision time."""
    summaries, shifted = [], shifted_parts(rows)
    for name in dict.fromkeys(row["method"] for row in rows):
        mine = [row for row in rows if row["method"] == name]
        layouts = [row for row in mine if row["part"] == HELD_OUT]
        suite = [row for row in mine if row["part"] == SUITE]
        summaries.append(
            {
                "method": name,
                "runs": max(row["runs"] for row in mine),
                "layouts": len(layouts),
                "layout_gap_percent": mean([row["gap_percent"] for row in layouts]),
                "worst_layout_gap_percent": max((row["gap_percent"] for row in layouts), default=math.nan),
                "best_known_on": sum(row["gap_percent"] == 0.0 for row in layouts),
                "aoi_over_bound": mean([row["aoi_over_bound"] for row in layouts]),
                "suite_gap_percent": mean([row["gap_percent"] for row in suite]),
                "shifted_gap_percent": {
                    part: mean([row["gap_percent"] for row in mine if row["part"] == part]) for part in shifted
                },
                "decision_ms": mean([row["decision_ms"] for row in mine]),
            }
        )
    return sorted(summaries, key=lambda s: (math.isnan(s["layout_gap_percent"]), s["layout_gap_percent"]))


def two_decimals(value: float) -> str:
    """A table cell: two decimals, a dash where the method has no scenario of that part."""
    return "-" if math.isnan(value) else f"{value:.2f}"


def write_gap(rows: list[dict], out: Path, note: str = "") -> list[dict]:
    """``gap.csv`` (every scenario and method) and ``gap.md`` (one row per method,
    `method_summaries`); returns the summaries."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / "gap.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    summaries, shifted = method_summaries(rows), shifted_parts(rows)
    columns = [*GAP_COLUMNS[:-1], *(f"{part}: mean gap (%)" for part in shifted), GAP_COLUMNS[-1]]
    table = [
        [
            s["method"],
            str(s["runs"]),
            two_decimals(s["layout_gap_percent"]),
            two_decimals(s["worst_layout_gap_percent"]),
            f"{s['best_known_on']} of {s['layouts']}",
            two_decimals(s["aoi_over_bound"]),
            two_decimals(s["suite_gap_percent"]),
            *(two_decimals(s["shifted_gap_percent"][part]) for part in shifted),
            f"{s['decision_ms']:.3g}",
        ]
        for s in summaries
    ]
    lines = markdown_table(columns, table) + [
        "",
        "Gap: (best-known return - the method's mean return) / |best-known return|, in %, per scenario; the "
        "best-known return of a scenario is the best mean over every method in this table. AoI / bound: the "
        "method's average AoI over the scenario's lower bound (one upload per slot). Decision: wall-clock ms per "
        "slot and episode of the test-set evaluation (16 episodes in one batch, one torch thread).",
    ]
    write_markdown(out / "gap.md", lines, note)
    (out / "gap.json").write_text(json.dumps(summaries, indent=2))
    return summaries

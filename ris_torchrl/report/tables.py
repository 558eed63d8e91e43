"""Results tables: runs grouped by the swept values, each metric's mean and 95 % CI across seeds."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

from .runs import Run, common_generations
from .stats import summarize

SUMMARY_COLUMNS = {
    "aoi": ("average AoI (slots)", 2),
    "energy_per_slot": ("UAV energy per slot (J)", 1),
    "upload_rate": ("upload rate", 3),
    "return": ("return", 0),
}


def _sort_key(value, hints: list[str]):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (0, float(value), "")
    text = str(value)
    return (1, hints.index(text) if text in hints else len(hints), text)


def group_runs(runs: list[Run], keys: list[str], hints: dict[str, list[str]]) -> dict[tuple, list[Run]]:
    """Runs grouped by their config values at ``keys``, groups ordered numerically or as the sweep
    listed the values (``hints``: key -> value strings in sweep order)."""
    groups: dict[tuple, list[Run]] = {}
    for run in runs:
        groups.setdefault(tuple(run.value(key) for key in keys), []).append(run)
    order = sorted(groups, key=lambda group: [_sort_key(v, hints.get(k, [])) for k, v in zip(keys, group)])
    return {group: groups[group] for group in order}


def results_table(groups: dict[tuple, list[Run]], keys: list[str]) -> list[dict]:
    """One row per group: its key values (and the method's display name ``algo.label``, where
    the runs are grouped by method), the number of seeds n, and each metric's mean, std and ci95."""
    rows = []
    for group, members in groups.items():
        row = dict(zip(keys, group))
        if "algo.name" in keys:
            row["algo.label"] = members[0].value("algo.label") or row["algo.name"]
        row["n"] = len(members)
        for metric in SUMMARY_COLUMNS:
            stats = summarize([run.summary[metric] for run in members if metric in run.summary])
            row.update({f"{metric}_{name}": stats[name] for name in ("mean", "std", "ci95")})
        rows.append(row)
    return rows


def trajectory_table(groups: dict[tuple, list[Run]], keys: list[str], ris_positions: list[list[float]]) -> list[dict]:
    """Per group, over its runs' evaluation episode 0: the UAV's mean horizontal distance (m) to the
    nearest RIS and to the device it schedules (where it uploads), each as the mean and 95 % CI
    across seeds (NaN for runs without the device positions)."""
    rows = []
    for group, members in groups.items():
        to_ris, to_device = [], []
        for run in members:
            path, _ = run.trajectory()
            to_ris.append(sum(min(math.dist(p, ris[:2]) for ris in ris_positions) for p in path) / len(path))
            distances = run.scheduled_distances()
            to_device.append(sum(distances) / len(distances) if distances else math.nan)
        ris, device = summarize(to_ris), summarize(to_device)
        rows.append(
            {
                **dict(zip(keys, group)),
                "n": ris["n"],
                "ris_distance_mean": ris["mean"],
                "ris_distance_ci95": ris["ci95"],
                "device_distance_mean": device["mean"],
                "device_distance_ci95": device["ci95"],
            }
        )
    return rows


CHECKPOINTS = (10, 25, 50, 100, 150)  # generations at which convergence.md reads the curves


def convergence_table(groups: dict[tuple, list[Run]], keys: list[str]) -> tuple[list[int], list[dict]]:
    """The evaluation return per group at the generations of `CHECKPOINTS` (and the last one)
    that every run evaluated: (those generations, rows with ``return_<g>_mean`` and ``_ci95``)."""
    curves = {group: [run.evaluations for run in runs] for group, runs in groups.items()}
    common = common_generations([run for runs in groups.values() for run in runs])
    if not common:
        return [], []
    generations = [g for g in CHECKPOINTS if g in common] + ([common[-1]] if common[-1] not in CHECKPOINTS else [])
    rows = []
    for group, runs in curves.items():
        row = dict(zip(keys, group), n=len(runs))
        for g in generations:
            stats = summarize([curve[g]["eval_return"] for curve in runs])
            row[f"return_{g}_mean"], row[f"return_{g}_ci95"] = stats["mean"], stats["ci95"]
        rows.append(row)
    return generations, rows


def write_convergence(generations: list[int], rows: list[dict], keys: list[str], out: Path, note: str = "") -> None:
    """``convergence.md``: the evaluation return per group at ``generations`` (mean ± 95 % CI), then ``note``."""
    lines = markdown_table(
        keys + ["seeds"] + [f"return at generation {g}" for g in generations],
        [
            [format_value(row[k]) for k in keys]
            + [str(row["n"])]
            + [mean_cell(row[f"return_{g}_mean"], row[f"return_{g}_ci95"], 0) for g in generations]
            for row in rows
        ],
    )
    lines += [
        "",
        "Evaluation return of the generation's fittest actor, mean ± 95 % confidence half-width across seeds.",
    ]
    write_markdown(out / "convergence.md", lines, note)


def format_value(value) -> str:
    """A config value as text: floats in their shortest form (3000.0 -> 3000, 5e-07)."""
    return f"{value:g}" if isinstance(value, float) else str(value)


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """The lines of a Markdown table of ``header`` and the cells of ``rows``."""
    return ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)] + [
        "| " + " | ".join(cells) + " |" for cells in rows
    ]


def write_markdown(file: Path, lines: list[str], note: str = "") -> None:
    """Write the Markdown ``lines`` to ``file``, then (if any) ``note`` as its last paragraph."""
    file.write_text("\n".join(lines + (["", note] if note else [])) + "\n")


def mean_cell(mean: float, ci: float, digits: int) -> str:
    """``mean ± ci`` with ``digits`` decimals (the mean alone where the interval is NaN)."""
    return f"{mean:.{digits}f}" if math.isnan(ci) else f"{mean:.{digits}f} ± {ci:.{digits}f}"


def provenance_line(runs: list[Run]) -> str:
    """``Runs of <dates> at commit(s) <hashes>.``: where the runs' numbers come from ("" without runs)."""
    if not runs:
        return ""
    commits = sorted({run.provenance[0] for run in runs})
    dates = sorted({run.provenance[1] for run in runs})
    span = dates[0] if len(dates) == 1 else f"{dates[0]} to {dates[-1]}"
    line = f"Runs of {span} at commit{'s' if len(commits) > 1 else ''} {', '.join(commits)}."
    machines = sorted({run.machine for run in runs if run.machine})
    if len(machines) == 1:
        line += f" Machine: {machines[0]}."
    elif machines:  # a re-run on one of them may differ from the others in the last digits
        line += f" Mixed machines ({len(machines)}): {'; '.join(machines)}."
    return line


def written_provenance(markdown: str) -> str:
    """The `provenance_line` a written table carries ("" where it has none: older reports)."""
    found = re.search(r"Runs of [^.]*\.", markdown)
    return found.group(0) if found else ""


def write_seeds(groups: dict[tuple, list[Run]], keys: list[str], out: Path) -> None:
    """``seeds.csv``: one row per run, its group's key values, its seed, each metric, the code's
    commit and date, and its directory."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / "seeds.csv").open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow([*keys, "seed", *SUMMARY_COLUMNS, "commit", "date", "directory"])
        for group, members in groups.items():
            for run in sorted(members, key=lambda member: member.value("seed")):
                metrics = [run.summary.get(metric, math.nan) for metric in SUMMARY_COLUMNS]
                writer.writerow([*group, run.value("seed"), *metrics, *run.provenance, run.directory])


def group_summaries(groups: dict[tuple, list[Run]]) -> dict[tuple, dict[str, dict[str, float]]]:
    """Per group and metric, `summarize` of its runs' values: what `welch_rows` tests."""
    return {
        group: {m: summarize([run.summary[m] for run in members if m in run.summary]) for m in SUMMARY_COLUMNS}
        for group, members in groups.items()
    }


def table_summaries(rows: list[dict], keys: list[str]) -> dict[tuple, dict[str, dict[str, float]]]:
    """The same from a written ``results.csv``'s rows (its means, standard deviations and seeds)."""
    return {
        tuple(row[k] for k in keys): {
            m: {"n": row["n"], "mean": row[f"{m}_mean"], "std": row[f"{m}_std"]} for m in SUMMARY_COLUMNS
        }
        for row in rows
    }


def write_tables(
    rows: list[dict],
    keys: list[str],
    missing: list[dict[str, str]],
    asked: int,
    out: Path,
    broken: dict[Path, str] | None = None,
    note: str = "",
) -> None:
    """``results.csv`` (all numbers) and ``results.md`` (mean ± 95 % CI, ``note``: the runs'
    commits and dates, then the missing runs and the unreadable ones that were skipped)."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / "results.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, list(rows[0]) if rows else keys + ["n"])
        writer.writeheader()
        writer.writerows(rows)
    header = keys + ["seeds"] + [label for label, _ in SUMMARY_COLUMNS.values()]
    lines = markdown_table(
        header,
        [
            [format_value(row[key]) for key in keys]
            + [str(row["n"])]
            + [mean_cell(row[f"{m}_mean"], row[f"{m}_ci95"], digits) for m, (_, digits) in SUMMARY_COLUMNS.items()]
            for row in rows
        ],
    )
    lines += [
        "",
        f"Mean ± 95 % confidence half-width across seeds (Student t); {asked - len(missing)} of {asked} runs finished.",
        " ".join(["Per-seed values: seeds.csv.", note]).strip(),
    ]
    if missing:
        lines += ["", "Missing runs:", ""]
        lines += ["- " + " ".join(f"{k}={v}" for k, v in run.items()) for run in missing]
    if broken:
        lines += ["", "Unreadable runs (skipped):", ""]
        lines += [f"- {directory}: {reason}" for directory, reason in broken.items()]
    (out / "results.md").write_text("\n".join(lines) + "\n")


def write_distances(rows: list[dict], keys: list[str], out: Path, note: str = "") -> None:
    """``trajectory.md``: the UAV's mean distance to the nearest RIS and to the scheduled device
    per group (mean ± 95 % CI)."""
    lines = markdown_table(
        keys + ["seeds", "mean distance to the RIS (m)", "mean distance to the scheduled device (m)"],
        [
            [format_value(row[k]) for k in keys]
            + [
                str(row["n"]),
                mean_cell(row["ris_distance_mean"], row["ris_distance_ci95"], 1),
                mean_cell(row["device_distance_mean"], row["device_distance_ci95"], 1),
            ]
            for row in rows
        ],
    )
    write_markdown(out / "trajectory.md", lines, note)

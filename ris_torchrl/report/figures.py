"""The report's figures (PNG and PDF): mean over seeds with 95 % confidence bars or bands."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import torch
from matplotlib.ticker import FormatStrFormatter, LogLocator

from ..conf import method_label
from ..envs import SystemConfig, device_layout
from ..plotting import plot_trajectories, save_figure
from .runs import Run, common_generations
from .stats import summarize
from .tables import format_value
from .words import AXIS_WORDS

PANELS = {"aoi": "average AoI (slots)", "energy_per_slot": "UAV energy per slot (J)"}
CURVES = {
    "eval_return": "evaluation return",
    "eval_aoi": "evaluation average AoI (slots)",
    "eval_energy_per_slot": "evaluation UAV energy per slot (J)",
}


def axis_label(key: str, given: str | None = None) -> str:
    """The words for config path ``key`` on an axis (``given``, the experiment's ``xlabel``, first)."""
    return given or AXIS_WORDS.get(key, key)


def row_names(rows: list[dict]) -> dict[str, str]:
    """``algo.name`` -> the method's display name: the rows' ``algo.label`` (the package's for
    results written before runs recorded it)."""
    return {
        row["algo.name"]: row.get("algo.label") or method_label(row["algo.name"]) for row in rows if "algo.name" in row
    }


def run_names(groups: dict[tuple, list[Run]]) -> dict[str, str]:
    """``algo.name`` -> the method's display name: the runs' ``algo.label`` (or the package's)."""
    runs = [run for members in groups.values() for run in members]
    return {run.value("algo.name"): run.value("algo.label") or method_label(run.value("algo.name")) for run in runs}


def _label(keys: list[str], values: tuple, among: list[tuple] | None = None, names: dict | None = None) -> str:
    """``values`` as a legend label (a method by its display name in ``names``); with ``among``
    (all groups' values), only the varying keys."""
    pairs = list(zip(keys, values))
    if among is not None:
        pairs = [pair for i, pair in enumerate(pairs) if len({g[i] for g in among}) > 1] or pairs[:1]
    names = names or {}
    text = [(key, names.get(v, v) if key == "algo.name" else format_value(v)) for key, v in pairs]
    if len(text) == 1:
        return text[0][1]
    return ", ".join(f"{AXIS_WORDS.get(key, key.split('.')[-1])} {value}" for key, value in text)


def _series(rows: list[dict], series_keys: list[str]) -> dict[str, list[dict]]:
    grouped: dict[str, list[dict]] = {}
    names = row_names(rows)
    for row in rows:
        grouped.setdefault(_label(series_keys, tuple(row[k] for k in series_keys), names=names), []).append(row)
    return grouped


def line_styles(groups: list[tuple]) -> list[dict]:
    """Plot keywords per group: with two or more varying keys, the last one picks the colour and
    the first one the dash, so a 3 x 3 grid reads as three colours in three dashes."""
    varying = [i for i in range(len(groups[0]) if groups else 0) if len({g[i] for g in groups}) > 1]
    if len(varying) < 2:
        return [{"color": f"C{n}"} for n in range(len(groups))]
    first, last = (list(dict.fromkeys(g[i] for g in groups)) for i in (varying[0], varying[-1]))
    dashes = ["-", "--", ":", "-."]
    return [
        {"color": f"C{last.index(g[varying[-1]])}", "linestyle": dashes[first.index(g[varying[0]]) % len(dashes)]}
        for g in groups
    ]


def _ci(values) -> np.ndarray:
    return np.nan_to_num(np.asarray(values, dtype=float))  # no bar where a CI is undefined (one seed)


def bars(rows: list[dict], keys: list[str], x: str, out: Path, xlabel: str | None = None) -> Path:
    """Grouped bars of AoI and energy per x category (one bar per series), 95 % CI error bars."""
    series_keys = [k for k in keys if k != x]
    series = _series(rows, series_keys) if series_keys else {"": rows}
    names = row_names(rows)
    categories = list(dict.fromkeys(_label([x], (row[x],), names=names) for row in rows))
    size = (max(4.0, 0.8 * len(categories)) * 2, 3.6 + (0.5 if len(series) > 1 else 0.0))
    fig, axes = plt.subplots(1, len(PANELS), figsize=size, layout="constrained")
    width = 0.8 / len(series)
    for ax, (metric, label) in zip(axes, PANELS.items()):
        for k, (name, members) in enumerate(series.items()):
            at = {_label([x], (row[x],), names=names): row for row in members}
            positions = [i + (k - (len(series) - 1) / 2) * width for i, c in enumerate(categories) if c in at]
            chosen = [at[c] for c in categories if c in at]
            ax.bar(
                positions,
                [r[f"{metric}_mean"] for r in chosen],
                width,
                yerr=_ci([r[f"{metric}_ci95"] for r in chosen]),
                capsize=3,
                label=name if len(series) > 1 else None,
                color=None if len(series) > 1 else "tab:blue",
            )
        ax.set_xticks(range(len(categories)), categories, rotation=30, ha="right")
        ax.set(ylabel=label, xlabel=axis_label(x, xlabel))
        ax.grid(axis="y", alpha=0.3)
    if len(series) > 1:  # one legend above both panels
        title = axis_label(series_keys[0]) if len(series_keys) == 1 else None
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(
            handles,
            labels,
            loc="outside upper center",
            ncol=min(len(series), 4),
            fontsize=8,
            title=title,
            title_fontsize=8,
        )
    return save_figure(fig, out / "bars.png", pdf=True)


def sweep(rows: list[dict], keys: list[str], x: str, out: Path, xlabel: str | None = None, logx: bool = False) -> Path:
    """AoI and energy against ``x``, one line per series, 95 % CI bands."""
    series = _series(rows, [k for k in keys if k != x])
    fig, axes = plt.subplots(1, len(PANELS), figsize=(10, 3.8))
    for ax, (metric, label) in zip(axes, PANELS.items()):
        for name, members in series.items():
            members = sorted(members, key=lambda r: r[x])
            xs = np.array([r[x] for r in members], dtype=float)
            mean = np.array([r[f"{metric}_mean"] for r in members])
            ci = _ci([r[f"{metric}_ci95"] for r in members])
            ax.plot(xs, mean, "o-", ms=4, label=name)
            ax.fill_between(xs, mean - ci, mean + ci, alpha=0.2)
        ax.set(xlabel=axis_label(x, xlabel), ylabel=label, xscale="log" if logx else "linear")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return save_figure(fig, out / "sweep.png", pdf=True)


def convergence(groups: dict[tuple, list[Run]], keys: list[str], out: Path) -> Path | None:
    """Evaluation return, AoI and energy against generation per group (runs with at least two
    evaluations), mean across seeds with 95 % CI bands; None if no group has curves."""
    curves = {}
    for group, members in groups.items():
        generations = common_generations(members)
        if len(generations) >= 2:
            curves[group] = (generations, [run.evaluations for run in members])
    if not curves:
        return None
    fig, axes = plt.subplots(1, len(CURVES), figsize=(13, 3.6))
    names = run_names(groups)
    for (group, (generations, evaluations)), style in zip(curves.items(), line_styles(list(curves))):
        for ax, (column, label) in zip(axes, CURVES.items()):
            stats = [summarize([curve[g][column] for curve in evaluations]) for g in generations]
            mean = np.array([s["mean"] for s in stats])
            ci = _ci([s["ci95"] for s in stats])
            ax.plot(generations, mean, lw=1.4, label=_label(keys, group, list(groups), names), **style)
            ax.fill_between(generations, mean - ci, mean + ci, alpha=0.2, facecolor=style["color"])
            ax.set(xlabel="generation", ylabel=label)
            ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return save_figure(fig, out / "convergence.png", pdf=True)


def trajectory(groups: dict[tuple, list[Run]], keys: list[str], out: Path) -> Path:
    """The first evaluation episode's UAV path of each group's lowest-seed run, on one map."""
    paths, uploads, names = {}, {}, run_names(groups)
    for group, members in groups.items():
        path, done = min(members, key=lambda r: r.config.seed).trajectory()
        name = _label(keys, group, list(groups), names)
        paths[name], uploads[name] = torch.tensor(path), torch.tensor(done)
    config = SystemConfig.from_config(next(iter(groups.values()))[0].config.env)
    return plot_trajectories(
        paths,
        device_layout(config),
        config,
        out / "trajectory.png",
        title="evaluation episode 0 (dots: uploads)",
        uploads=uploads,
        pdf=True,
    )


def pareto(rows: list[dict], keys: list[str], x: str, out: Path, xlabel: str | None = None, logy: bool = False) -> Path:
    """Average AoI against UAV energy per slot, each series a line through its x values (annotated),
    95 % CI bars on both axes; the non-dominated points ringed."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    annotated = False
    for name, members in _series(rows, [k for k in keys if k != x]).items():
        members = sorted(members, key=lambda r: r[x])
        energy = [r["energy_per_slot_mean"] for r in members]
        aoi = [r["aoi_mean"] for r in members]
        ax.errorbar(
            energy,
            aoi,
            xerr=_ci([r["energy_per_slot_ci95"] for r in members]),
            yerr=_ci([r["aoi_ci95"] for r in members]),
            fmt="o-",
            ms=4,
            capsize=2,
            label=name,
        )
        if len({(round(e, 6), round(a, 6)) for e, a in zip(energy, aoi)}) > 1:
            annotated = True
            for r, e, a in zip(members, energy, aoi):
                ax.annotate(f"{r[x]:g}", (e, a), textcoords="offset points", xytext=(4, 4), fontsize=7)
    points = [(r["energy_per_slot_mean"], r["aoi_mean"]) for r in rows]
    front = [p for p in points if not any(q[0] <= p[0] and q[1] <= p[1] and q != p for q in points)]
    ax.scatter(*zip(*front), s=160, facecolors="none", edgecolors="black", label="non-dominated")
    title = f"point labels: {axis_label(x, xlabel)}" if annotated else None
    ax.set(xlabel=PANELS["energy_per_slot"], ylabel=PANELS["aoi"], title=title, yscale="log" if logy else "linear")
    if logy:  # plain numbers on the log axis (10, 12, 15, 20, 30, ...), not powers of ten
        ax.yaxis.set_minor_locator(LogLocator(subs=(1.2, 1.5, 2.0, 3.0, 4.0, 6.0)))
        for axis_formatter in (ax.yaxis.set_major_formatter, ax.yaxis.set_minor_formatter):
            axis_formatter(FormatStrFormatter("%g"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, out / "pareto.png", pdf=True)


def heldout(rows: list[dict], out: Path) -> Path:
    """Per test scenario: the policy's return minus Greedy's (mean over seeds, 95 % CI bars), and
    the specialist's minus Greedy's where one was trained there."""
    names = [row["scenario"] for row in rows]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.45 * len(names)), 3.6))
    at = np.arange(len(names))
    ax.bar(
        at,
        [r["difference_mean"] for r in rows],
        0.7,
        yerr=_ci([r["difference_ci95"] for r in rows]),
        capsize=2,
        color="tab:blue",
        label="policy trained on random layouts",
    )
    special = [(i, r["specialist_return"] - r["greedy_return_mean"]) for i, r in enumerate(rows) if r["specialists"]]
    if special:
        ax.plot(*zip(*special), "D", color="tab:orange", label="specialist trained on the scenario")
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(at, names, rotation=60, ha="right", fontsize=8)
    ax.set(xlabel="test scenario (held-out layouts, then the suite)", ylabel="return minus Greedy's")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return save_figure(fig, out / "heldout.png", pdf=True)


def gap(summaries: list[dict], out: Path) -> Path:
    """The quality-compute frontier: each method's mean gap to the best-known return over the
    held-out layouts against its decision time (log scale)."""
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    gaps = [s["layout_gap_percent"] for s in summaries]
    spacing, label_y = 0.05 * (max(gaps) - min(gaps) or 1.0), -math.inf  # labels at least this far apart
    for s in sorted(summaries, key=lambda s: s["layout_gap_percent"]):
        point = (s["decision_ms"], s["layout_gap_percent"])
        label_y = max(point[1], label_y + spacing)
        ax.plot(*point, "o", color="tab:blue")
        ax.annotate(
            s["method"],
            point,
            xytext=(point[0] * 1.3, label_y),
            fontsize=7,
            va="center",
            arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.5},
        )
    ax.set_xscale("log")
    times = [s["decision_ms"] for s in summaries]
    ax.set_xlim(min(times) / 2, max(times) * 200)  # room for the labels right of the points
    ax.set(xlabel="decision time (ms per slot and episode, one core)", ylabel="mean gap to the best-known return (%)")
    ax.grid(alpha=0.3)
    return save_figure(fig, out / "gap.png", pdf=True)

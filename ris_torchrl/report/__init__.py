"""ris-report: aggregate the run directories of one or more `ris-train -m` sweeps into results
tables, per-seed values, significance tests and the experiment's figures.

examples:
  ris-report multirun/compare/2026-12-12_03-16-40               writes <sweep dir>/report/
  ris-report multirun/zmin/<a> multirun/zmin/<b> --out docs/results/zmin
  ris-report --status multirun/scenarios/<time>                 finished, running, interrupted,
                                                                not started; the time left
  ris-report --redraw docs/results/zmin                         a written report's bars, sweep
                                                                and pareto figures drawn again,
                                                                its tests written again

files written (into --out, default <first sweep>/report/):
  results.csv, results.md   per group of runs (the swept values), each metric's mean, std and
                            95 % interval across seeds (Student t); the runs' commits and dates
  seeds.csv                 one row per run: its seed, each metric, its commit, date, directory
  tests.csv, tests.md       with report.reference: each group against the reference group,
                            Welch's t-test: difference, its 95 % interval, p-value
  <figure>.png, .pdf        the experiment's report.figures: bars, sweep, pareto, convergence
                            (+ convergence.md), trajectory (+ trajectory.md), heldout (+ heldout.md,
                            .csv, .json), gap (+ gap.md, .csv, .json)

What to draw comes from the sweep's report block (conf/experiment/<name>.yaml): figures; x (the
config path on the x axis); series (config paths that name a curve, default algo.name); xlabel,
logx and (pareto) logy; reference (config path -> value of the group the tests compare with,
e.g. {algo.name: greedy}). Partial sweeps are reported as they stand; the runs still missing are
listed.
"""

from __future__ import annotations

import argparse
import csv
import sys
from importlib import resources
from pathlib import Path

from omegaconf import OmegaConf

from .runs import Run, collect, expected_runs, sweep_config
from .stats import summarize
from .tables import (
    convergence_table,
    format_value,
    group_runs,
    group_summaries,
    provenance_line,
    results_table,
    table_summaries,
    trajectory_table,
    write_convergence,
    write_distances,
    write_seeds,
    write_tables,
    written_provenance,
)
from .welch_tables import welch_rows, write_tests

__all__ = ["Run", "collect", "expected_runs", "main", "report", "summarize"]


def sweep_order(expected: list[dict[str, str]], keys: list[str]) -> dict[str, list[str]]:
    """Per config path, its values in the order the sweep lists them; a group override
    (``algo=ipdqn``) stands for its ``algo.*`` paths."""
    hints = {}
    for key in keys:
        for candidate in (key, key.split(".")[0]):
            values = [run[candidate] for run in expected if candidate in run]
            if values:
                hints[key] = list(dict.fromkeys(values))
                break
    return hints


FIGURES = ("bars", "sweep", "pareto", "convergence", "trajectory", "heldout", "gap")
TABLE_FIGURES = ("bars", "sweep", "pareto")  # drawn from the results table alone


def report_keys(settings: dict) -> tuple[list[str], str | None, list[str]]:
    """The report block's series (config paths naming a curve), x and the keys grouping the runs."""
    series = settings.get("series", "algo.name")
    series = [series] if isinstance(series, str) else list(series)
    x = settings.get("x")
    return series, x, list(dict.fromkeys(series + ([x] if x else [])))


def report_reference(settings: dict, keys: list[str]) -> dict[str, str]:
    """The report block's reference (config path -> value), each path one of the report's keys."""
    reference = {str(k): format_value(v) for k, v in (settings.get("reference") or {}).items()}
    unknown = [k for k in reference if k not in keys]
    if unknown:
        raise ValueError(f"report.reference has {unknown[0]!r}: allowed the report's keys {', '.join(keys)}")
    return reference


def report(sweep_dirs: list[Path], out: Path) -> list[dict]:
    """Write ``results.csv``, ``results.md``, ``seeds.csv``, the tests against ``report.reference``
    and the figures of the sweeps into ``out``; returns the table rows."""
    block = sweep_config(sweep_dirs[0]).get("report")  # none for a sweep without an experiment
    settings = OmegaConf.to_container(block) if block else {}
    series, x, keys = report_keys(settings)
    for figure in settings.get("figures", ["bars"]):
        if figure not in FIGURES:
            raise ValueError(f"report.figures has {figure!r}: allowed {', '.join(FIGURES)}")
    runs, missing, asked, broken = collect(sweep_dirs)
    for directory, reason in broken.items():
        print(f"warning: skipped {directory}: {reason}", file=sys.stderr)
    hints = sweep_order(asked, keys)
    groups = group_runs(runs, keys, hints)
    rows = results_table(groups, keys)
    note = provenance_line(runs)  # the runs' dates and commits, under every table
    write_tables(rows, keys, missing, len(asked), out, broken, note)
    write_seeds(groups, keys, out)
    reference = report_reference(settings, keys)
    if reference:
        write_tests(welch_rows(group_summaries(groups), keys, reference), keys, reference, out, note)
    if rows:
        for figure in settings.get("figures", ["bars"]):
            if figure in TABLE_FIGURES:
                draw_table_figure(figure, rows, keys, settings, out)
            else:
                draw_run_figure(figure, runs, group_runs(runs, series, hints), series, groups, keys, out, note)
    return rows


def draw_table_figure(figure: str, rows: list[dict], keys: list[str], settings: dict, out: Path) -> None:
    """One of `TABLE_FIGURES` from the results table's ``rows``."""
    from . import figures  # matplotlib and torch, imported on use: ``ris-report --help`` stays instant

    x, xlabel = settings.get("x"), settings.get("xlabel")
    if figure == "bars":
        figures.bars(rows, keys, x or keys[0], out, xlabel)
    elif figure == "sweep":
        figures.sweep(rows, keys, x, out, xlabel, settings.get("logx", False))
    else:
        figures.pareto(rows, keys, x, out, xlabel, settings.get("logy", False))


def draw_run_figure(
    figure: str,
    runs: list[Run],
    by_series: dict,
    series: list[str],
    groups: dict,
    keys: list[str],
    out: Path,
    note: str = "",
) -> None:
    """A figure that needs the runs themselves (convergence, trajectory, heldout, gap) and its tables
    (``note`` under them): ``by_series`` groups the runs by ``series`` (the curves), ``groups``
    by all ``keys``."""
    from . import figures

    if figure == "trajectory":
        figures.trajectory(groups, keys, out)
        write_distances(trajectory_table(groups, keys, list(runs[0].config.env.ris_positions)), keys, out, note)
    elif figure == "convergence":
        figures.convergence(by_series, series, out)
        generations, curves = convergence_table(by_series, series)
        if curves:
            write_convergence(generations, curves, series, out, note)
    elif figure == "heldout":
        from .heldout import heldout_rows, write_heldout

        tested = heldout_rows(runs)
        if tested:
            write_heldout(tested, out, note)
            figures.heldout(tested, out)
    else:
        from .gap import gap_rows, write_gap

        rows = gap_rows(runs)
        if rows:
            figures.gap(write_gap(rows, out, note), out)


def redraw(directory: Path, experiment: str) -> list[str]:
    """Draw the table figures (bars, sweep, pareto) of a written report again from its
    ``results.csv`` and the report block of ``conf/experiment/<experiment>.yaml``, and write its
    tests against ``report.reference`` from the same table (Welch's test needs only each group's
    mean, standard deviation and seeds): today's labels and tests on a sweep whose runs are gone.
    Returns the files drawn or written."""
    path = resources.files("ris_torchrl") / "conf" / "experiment" / f"{experiment}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no conf/experiment/{experiment}.yaml: name the experiment with --experiment")
    block = OmegaConf.load(str(path)).get("report")
    settings = OmegaConf.to_container(block) if block else {}
    _, _, keys = report_keys(settings)
    with (directory / "results.csv").open() as stream:
        rows = [{key: _number(value) for key, value in row.items()} for row in csv.DictReader(stream)]
    drawn = [figure for figure in settings.get("figures", ["bars"]) if figure in TABLE_FIGURES]
    for figure in drawn:
        draw_table_figure(figure, rows, keys, settings, directory)
    reference = report_reference(settings, keys)
    if reference:
        origin = written_provenance((directory / "results.md").read_text())
        note = f"{origin} Tested from results.csv (each group's mean, standard deviation and seeds).".strip()
        write_tests(welch_rows(table_summaries(rows, keys), keys, reference), keys, reference, directory, note)
        drawn.append("tests")
    return drawn


def _number(text: str):
    """A results.csv cell as the value it was: an int, a float, or the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv: list[str] | None = None) -> None:
    """The ``ris-report`` command line (``argv``: its arguments, default ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(
        prog="ris-report", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (each holds multirun.yaml)")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default: <first sweep>/report)")
    parser.add_argument(
        "--status", action="store_true", help="list the runs finished, running, interrupted, not started; the time left"
    )
    parser.add_argument(
        "--redraw",
        action="store_true",
        help="the arguments are written reports (results.csv): draw their bars, sweep and pareto figures "
        "and write their tests again",
    )
    parser.add_argument("--experiment", default=None, help="--redraw: the experiment (default: the directory's name)")
    args = parser.parse_args(argv)
    if args.status:
        from .status import status_text

        try:
            print("\n\n".join(status_text(sweep) for sweep in args.sweeps))
        except FileNotFoundError as error:
            parser.error(str(error))
        return
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    if args.redraw:
        for directory in args.sweeps:
            try:
                drawn = redraw(directory, args.experiment or directory.name)
            except FileNotFoundError as error:
                parser.error(str(error))
            print(f"{directory}: {', '.join(drawn) or 'nothing'} drawn again")
        return
    out = args.out or args.sweeps[0] / "report"
    try:
        report(args.sweeps, out)
    except FileNotFoundError as error:
        parser.error(str(error))
    print((out / "results.md").read_text())
    print(f"written to {out}")

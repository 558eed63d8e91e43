"""``ris-report``: aggregate the run directories of one or more ``ris-train -m`` sweeps into a
results table (CSV and Markdown) and the experiment's figures (PNG and PDF).

    ris-report multirun/compare/2026-12-12_03-16-40            # writes <sweep dir>/report/
    ris-report multirun/zmin/<a> multirun/zmin/<b> --out docs/results/zmin

What to draw comes from the experiment's ``report`` block (``conf/experiment/*.yaml``): ``figures``
(bars, sweep, convergence with its table ``convergence.md``, trajectory, pareto, heldout with its
tables ``heldout.md`` and ``heldout.csv``), ``x`` (the
config path on the x axis), ``series`` (config paths that name a curve; default ``algo.name``),
``xlabel``, ``logx`` and (pareto) ``logy``. Partial sweeps are reported as they stand, and the
runs still missing are listed.

    ris-report --status multirun/scenarios/<time>    # finished, running, interrupted, not started; time left
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from omegaconf import OmegaConf

from .runs import Run, collect, expected_runs, sweep_config
from .stats import summarize
from .tables import (
    convergence_table,
    group_runs,
    results_table,
    trajectory_table,
    write_convergence,
    write_distances,
    write_tables,
)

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


def report(sweep_dirs: list[Path], out: Path) -> list[dict]:
    """Write ``results.csv``, ``results.md`` and the figures of the sweeps into ``out``; returns the table rows."""
    from . import figures  # matplotlib and torch, imported on use: ``ris-report --help`` stays instant

    settings = OmegaConf.to_container(sweep_config(sweep_dirs[0]).get("report") or {})
    series = settings.get("series", "algo.name")
    series = [series] if isinstance(series, str) else list(series)
    x = settings.get("x")
    keys = list(dict.fromkeys(series + ([x] if x else [])))
    runs, missing, asked, broken = collect(sweep_dirs)
    for directory, reason in broken.items():
        print(f"warning: skipped {directory}: {reason}", file=sys.stderr)
    hints = sweep_order(asked, keys)
    groups = group_runs(runs, keys, hints)
    rows = results_table(groups, keys)
    write_tables(rows, keys, missing, len(asked), out, broken)
    if rows:
        for figure in settings.get("figures", ["bars"]):
            if figure == "bars":
                figures.bars(rows, keys, x or keys[0], out, settings.get("xlabel"))
            elif figure == "sweep":
                figures.sweep(rows, keys, x, out, settings.get("xlabel"), settings.get("logx", False))
            elif figure == "pareto":
                figures.pareto(rows, keys, x, out, settings.get("xlabel"), settings.get("logy", False))
            elif figure == "trajectory":
                figures.trajectory(groups, keys, out)
                distances = trajectory_table(groups, keys, list(runs[0].config.env.ris_positions))
                write_distances(distances, keys, out)
            elif figure == "convergence":
                by_series = group_runs(runs, series, hints)
                figures.convergence(by_series, series, out)
                generations, curves = convergence_table(by_series, series)
                if curves:
                    write_convergence(generations, curves, series, out)
            elif figure == "heldout":
                from .heldout import heldout_rows, write_heldout

                tested = heldout_rows(runs)
                if tested:
                    write_heldout(tested, out)
                    figures.heldout(tested, out)
            else:
                raise ValueError(
                    f"report.figures has {figure!r}: allowed bars, sweep, convergence, trajectory, pareto, heldout"
                )
    return rows


def main(argv: list[str] | None = None) -> None:
    """The ``ris-report`` command line (``argv``: its arguments, default ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(prog="ris-report", description=__doc__.splitlines()[0])
    parser.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (each holds multirun.yaml)")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default: <first sweep>/report)")
    parser.add_argument(
        "--status", action="store_true", help="list the runs finished, running, interrupted, not started; the time left"
    )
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
    out = args.out or args.sweeps[0] / "report"
    try:
        report(args.sweeps, out)
    except FileNotFoundError as error:
        parser.error(str(error))
    print((out / "results.md").read_text())
    print(f"written to {out}")

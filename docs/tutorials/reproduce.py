"""Reproduce one of the paper's figures: run an experiment's Hydra multirun, then aggregate it.

1. ``ris-train -m +experiment=<name>`` runs the experiment's sweep (methods x parameters x seeds,
   ``conf/experiment/<name>.yaml``), two runs at a time on the joblib launcher, one run directory
   per point under the sweep directory;
2. ``ris-report <sweep dir>`` reads the run directories and writes ``results.csv``,
   ``results.md`` (mean ± 95 % confidence half-width across seeds, and the runs still missing)
   and the figures as PNG and PDF.

Run ``python docs/tutorials/reproduce.py`` for the smoke variant of ``phases`` (about 20 s),
``--experiment smoke/compare`` for another smoke variant, ``--experiment compare`` for the real
one (about 40 minutes on 2 CPU cores, measured 2026-12-12), ``--launcher serial`` to run in this process one run after
another, ``--launcher slurm`` on a SLURM cluster.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

# ``ris-train`` and ``ris-report`` of this Python environment, whichever way it was installed.
RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]
RIS_REPORT = [sys.executable, "-c", "from ris_torchrl.report import main; main()"]


def main(out: str | Path | None = None, *, experiment: str = "smoke/phases", launcher: str = "local") -> dict:
    """Runs ``experiment``'s sweep into ``<out>/sweep`` and its report into ``<out>/report``
    (``out``: a temporary directory by default); returns the report's paths and table."""
    out = Path(out or tempfile.mkdtemp(prefix="ris-reproduce-"))
    sweep, report = out / "sweep", out / "report"
    subprocess.run(
        [*RIS_TRAIN, "-m", f"+experiment={experiment}", f"launcher={launcher}", f"hydra.sweep.dir={sweep}"], check=True
    )
    subprocess.run([*RIS_REPORT, str(sweep), "--out", str(report)], check=True)
    figures = sorted(path.name for path in report.glob("*.png"))
    print(f"figures in {report}: {', '.join(figures)}")
    return {"sweep": sweep, "report": report, "figures": figures, "table": (report / "results.md").read_text()}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--experiment",
        default="smoke/phases",
        help="compare, lr, convergence, zmin, emax, trajectory, phases, pareto, or smoke/<name>",
    )
    parser.add_argument("--launcher", default="local", choices=["local", "serial", "slurm"])
    parser.add_argument("--out", default=None, help="where the sweep and its report go (default: a temporary dir)")
    args = parser.parse_args()
    main(args.out, experiment=args.experiment, launcher=args.launcher)

"""Train AO-IPDQN with the ``ris-train`` command, then read the run directory it writes.

1. run ``ris-train algo=ipdqn`` as a subprocess with a small budget (the ``smoke`` trainer plus a
   few overrides) and a chosen run directory (``hydra.run.dir=...``);
2. read ``metrics.csv`` (one row per generation) and ``summary.json`` (the final evaluation);
3. draw a curve of your own from ``metrics.csv`` and look at the two plots of the run,
   ``convergence.png`` and ``trajectory.png``.

Run ``python docs/tutorials/train_cli.py`` (about 10 s on a CPU: 10 generations of the smoke
trainer), ``--quick`` for a few seconds of training (2 generations of a tiny problem), ``--show`` to open the plots. The
paper-scale run is ``ris-train algo=ipdqn`` (trainer ``default``).
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

RUN_FILES = ("config.yaml", "metrics.csv", "checkpoint.pt", "summary.json", "convergence.png", "trajectory.png", "logs")

# A few seconds of training: a population of 2 on 8-slot episodes, small networks.
QUICK = [
    "algo.population=2",
    "env.n_slots=8",
    "algo.hidden_sizes=[32,32]",
    "trainer.batch_size=8",
    "trainer.learning_starts=8",
    "trainer.progress=false",
]


# ``ris-train`` of this Python environment, whichever way it was installed.
RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]


# --8<-- [start:read_metrics]
def read_metrics(run_dir: Path) -> list[dict[str, float]]:
    """``metrics.csv`` as a list of rows; empty cells (generations without evaluation) are NaN."""
    with (run_dir / "metrics.csv").open() as stream:
        return [
            {key: float(value) if value else float("nan") for key, value in row.items()}
            for row in csv.DictReader(stream)
        ]


# --8<-- [end:read_metrics]


def main(
    run_dir: str | Path | None = None, *, generations: int = 10, quick: bool = False, seed: int = 0, show: bool = False
) -> dict:
    """Trains AO-IPDQN through the CLI into ``run_dir`` (a temporary directory by default) and
    returns the summary, the metrics rows and the run directory."""
    run_dir = Path(run_dir) if run_dir is not None else Path(tempfile.mkdtemp(prefix="ipdqn-"))

    # --- 1. train: any config value can be overridden on the command line -----------------------
    command = [
        *RIS_TRAIN,
        "algo=ipdqn",
        "trainer=smoke",
        f"trainer.generations={generations}",
        f"seed={seed}",
        f"hydra.run.dir={run_dir}",
    ]
    if quick:
        command += QUICK
    print("$", " ".join(command))
    subprocess.run(command, check=True)
    missing = [name for name in RUN_FILES if not (run_dir / name).exists()]
    if missing:
        raise RuntimeError(f"ris-train did not write {missing} into {run_dir}")

    # --- 2. read metrics.csv and summary.json ---------------------------------------------------
    rows = read_metrics(run_dir)
    print(
        f"\n{'gen':>4} {'frames':>7} {'best':>9} {'mean':>9} {'AoI':>6} {'energy':>7} {'eps':>5} "
        f"{'loss_value':>10} {'eval AoI':>8}"
    )
    for row in rows:
        print(
            f"{row['generation']:4.0f} {row['frames']:7.0f} {row['train_return_max']:9.1f} "
            f"{row['train_return_mean']:9.1f} {row['train_aoi']:6.2f} {row['train_energy']:7.1f} "
            f"{row['epsilon']:5.2f} {row['loss_value']:10.4f} {row['eval_aoi']:8.2f}"
        )
    summary = json.loads((run_dir / "summary.json").read_text())
    n = summary["episodes"]
    print(f"\nfinal evaluation of the best actor over {n} episodes:")
    for name, unit in (("aoi", ""), ("energy_per_slot", " J"), ("upload_rate", " per slot"), ("return", "")):
        print(f"  {name:16s} {summary[name]:10.3f} +- {summary[name + '_sem']:.3f}{unit}")

    # --- 3. a plot of your own, and the run's plots ---------------------------------------------
    figure, axis = plt.subplots(figsize=(5, 3))
    axis.plot([r["generation"] for r in rows], [r["train_return_max"] for r in rows], label="best individual")
    axis.plot([r["generation"] for r in rows], [r["train_return_mean"] for r in rows], label="population mean")
    axis.set_xlabel("generation")
    axis.set_ylabel("episode return (fitness)")
    axis.legend()
    figure.tight_layout()
    figure.savefig(run_dir / "fitness.png", dpi=100)
    plt.close(figure)
    if show:
        for name in ("fitness.png", "convergence.png", "trajectory.png"):
            plt.figure(name)
            plt.imshow(plt.imread(run_dir / name))
            plt.axis("off")
        plt.show()
    print(f"\nplots: {run_dir / 'convergence.png'}, {run_dir / 'trajectory.png'}, {run_dir / 'fitness.png'}")
    return {"summary": summary, "metrics": rows, "run_dir": run_dir}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", default=None, help="where ris-train writes (default: a temporary directory)")
    parser.add_argument("--generations", type=int, default=None, help="default: 10, or 2 with --quick")
    parser.add_argument("--quick", action="store_true", help="a few seconds of training")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--show", action="store_true", help="open the plots in a window")
    args = parser.parse_args()
    generations = args.generations or (2 if args.quick else 10)
    main(args.run_dir, generations=generations, quick=args.quick, seed=args.seed, show=args.show)

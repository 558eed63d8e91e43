"""Seconds per generation of ``ris-train`` runs on this tree's code against an earlier commit's
code, in one run: each measurement is a fresh process (one torch thread), the trees alternating.

    python benchmarks/versus_commit.py --commit c589805 [--algos generalist hppo] [--generations 3] [--pairs 2]

The commit's code is checked out into a temporary git worktree and imported from there
(``PYTHONPATH``); both use this environment's packages. A generation's seconds are its collection
and update seconds from ``metrics.csv`` (evaluations excluded), the first generation left out
(warm-up). The ratio is the commit's over this tree's: above 1 is faster here. Figures go to
benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
from pathlib import Path

import torch
from fresh_run import metrics_rows

ROOT = Path(__file__).resolve().parents[1]


def seconds_per_generation(tree: Path, algo: str, generations: int) -> tuple[float, float]:
    """One run's mean collection and update seconds per generation (after the first) of ``tree``'s code."""
    overrides = [f"algo={algo}", "seed=0", f"trainer.generations={generations}", f"trainer.eval_every={generations}"]
    overrides += ["trainer.eval_episodes=1", "trainer.references=[]"]
    rows = metrics_rows(overrides, {**os.environ, "PYTHONPATH": str(tree)})[1:]
    return tuple(sum(float(row[key]) for row in rows) / len(rows) for key in ("rollout_s", "update_s"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--commit", required=True, help="the earlier code (any git revision)")
    parser.add_argument("--algos", nargs="+", default=["generalist", "hppo"])
    parser.add_argument("--generations", type=int, default=3, help="generations per run (the first is warm-up)")
    parser.add_argument("--pairs", type=int, default=2, help="runs of each tree per method, alternating")
    args = parser.parse_args()
    if args.generations < 2:
        raise SystemExit(f"--generations={args.generations} is invalid: allowed >= 2 (the first is warm-up)")
    with tempfile.TemporaryDirectory() as directory:
        earlier = Path(directory) / "earlier"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(earlier), args.commit], check=True)
        try:
            times = {(algo, tree): [] for algo in args.algos for tree in ("commit", "here")}
            for algo in args.algos:
                for _ in range(args.pairs):
                    times[algo, "commit"].append(seconds_per_generation(earlier, algo, args.generations))
                    times[algo, "here"].append(seconds_per_generation(ROOT, algo, args.generations))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(earlier)], check=True)
    timed = args.generations - 1
    print(f"torch {torch.__version__}, 1 thread, {timed} timed generations per run, {args.pairs} pairs\n")
    print(f"| method | code | collection s | update s | s per generation, each run | {args.commit} / here |")
    print("| --- | --- | --- | --- | --- | --- |")
    for algo in args.algos:
        total = {tree: [sum(run) for run in times[algo, tree]] for tree in ("commit", "here")}
        ratio = sum(total["commit"]) / sum(total["here"])
        for tree, name in (("commit", args.commit), ("here", "this tree")):
            runs = times[algo, tree]
            collection, update = (sum(run[i] for run in runs) / len(runs) for i in (0, 1))
            each = ", ".join(f"{s:.2f}" for s in total[tree])
            print(f"| {algo} | {name} | {collection:.2f} | {update:.2f} | {each} | {ratio:.2f} |")


if __name__ == "__main__":
    main()

"""What ``portable=true`` costs: seconds per generation (collection + update, from ``metrics.csv``)
of the same run with and without it, each run in a fresh process, the two alternating.

    python benchmarks/portable.py [--algo ipdqn] [--generations 5] [--pairs 2]

The code paths are read when torch loads, so each measurement is a ``ris-train`` process of its
own (one torch thread); the ratio is portable over default, so above 1 is slower.
"""

from __future__ import annotations

import argparse

from fresh_run import metrics_rows


def seconds_per_generation(algo: str, generations: int, portable: bool) -> float:
    """One ``ris-train`` run's mean collection + update seconds per generation."""
    overrides = [f"algo={algo}", "seed=0", f"trainer.generations={generations}", f"portable={str(portable).lower()}"]
    rows = metrics_rows(overrides)
    return sum(float(row["rollout_s"]) + float(row["update_s"]) for row in rows) / len(rows)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", default="ipdqn")
    parser.add_argument("--generations", type=int, default=5)
    parser.add_argument("--pairs", type=int, default=2)
    args = parser.parse_args()
    default, portable = [], []
    for _ in range(args.pairs):
        default.append(seconds_per_generation(args.algo, args.generations, False))
        portable.append(seconds_per_generation(args.algo, args.generations, True))
    print(f"{args.algo}, {args.generations} generations, {args.pairs} pairs (s per generation)")
    print(f"  default   {' '.join(f'{s:6.2f}' for s in default)}")
    print(f"  portable  {' '.join(f'{s:6.2f}' for s in portable)}")
    print(f"  portable / default: {sum(portable) / sum(default):.2f}")

"""A custom scenario through configuration only: 15 devices, two RISs, logistic harvesting, 600 m.

Every field of :class:`ris_torchrl.envs.SystemConfig` is a config value, so a new scenario needs
no code. The same scenario, two ways:

1. on the command line: ``ris-train algo=greedy env.n_devices=15
   'env.ris_positions=[[100.0,100.0,20.0],[300.0,300.0,20.0]]' env.harvest=logistic
   env.x_max=600 env.y_max=600 trainer=smoke`` (the Greedy heuristic needs no training: ``ris-train`` only
   evaluates it and writes ``summary.json`` and ``trajectory.png``);
2. in Python: ``SystemConfig(...)`` with the same fields, evaluated with
   :func:`ris_torchrl.evaluation.evaluate` under the same protocol (same numbers as route 1),
   then next to the default scenario.

A bad value is rejected on construction with a ``ValueError`` naming the field and the allowed
range (``ris-train`` prints it and exits with status 2).

Run ``python docs/tutorials/custom_scenario.py`` (about 15 s on a CPU) or add ``--quick``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from ris_torchrl.envs import SystemConfig
from ris_torchrl.evaluation import evaluate, save_trajectory
from ris_torchrl.policies import GreedyPolicy

SCENARIO = {
    "n_devices": 15,
    "ris_positions": [[100.0, 100.0, 20.0], [300.0, 300.0, 20.0]],  # the nearer RIS serves (Remark 1)
    "harvest": "logistic",  # saturating harvester (Remark 3)
    "x_max": 600.0,
    "y_max": 600.0,
}
OVERRIDES = [
    "algo=greedy",
    "env.n_devices=15",
    "env.ris_positions=[[100.0,100.0,20.0],[300.0,300.0,20.0]]",
    "env.harvest=logistic",
    "env.x_max=600",
    "env.y_max=600",
    "trainer=smoke",
]


# ``ris-train`` of this Python environment, whichever way it was installed.
RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]


def from_cli(run_dir: Path) -> dict:
    """Route 1: the scenario as command-line overrides; returns the run's summary."""
    command = [*RIS_TRAIN, *OVERRIDES, f"hydra.run.dir={run_dir}"]
    print("$", " ".join(command))  # in a shell, quote the ris_positions override
    subprocess.run(command, check=True)
    resolved = (run_dir / "config.yaml").read_text()  # the full config, every env field included
    if "harvest: logistic" not in resolved or "n_devices: 15" not in resolved:
        raise RuntimeError(f"the overrides are missing from {run_dir / 'config.yaml'}")
    return json.loads((run_dir / "summary.json").read_text())


EVAL_SEED = 12345  # ris-train's trainer.eval_seed: the episodes every reported figure uses


def from_python(n_slots: int = 24, episodes: int = 2, seed: int = EVAL_SEED) -> dict:
    """Route 2: the scenario as a ``SystemConfig``, Greedy evaluated as ``ris-train`` does
    (the smoke trainer: 2 episodes of 24 slots on the evaluation seed)."""
    config = SystemConfig(**SCENARIO, n_slots=n_slots)
    summary, _, _ = evaluate(GreedyPolicy, config, episodes, seed)
    return summary


def compare(run_dir: Path, *, episodes: int, n_slots: int, seed: int = EVAL_SEED) -> dict:
    """Greedy on the default scenario, the custom one and the custom one without its RISs
    (phase controller ``off``), on the evaluation episodes of ``ris-train``; saves the trajectories."""
    custom = SystemConfig(**SCENARIO, n_slots=n_slots)
    results = {}
    for name, system in (
        ("default", SystemConfig(n_slots=n_slots)),
        ("custom", custom),
        ("no_ris", custom.replace(phase="off")),
    ):
        summary, rollout, env = evaluate(GreedyPolicy, system, episodes, seed)
        results[name] = summary
        save_trajectory(rollout, env, run_dir / f"greedy_{name}.png", title=f"Greedy, {name} scenario")
    print(f"\nGreedy over {episodes} episodes of {n_slots} slots (mean +- standard error):")
    for name, summary in results.items():
        print(
            f"  {name:8s} AoI {summary['aoi']:6.2f} +- {summary['aoi_sem']:.2f}   "
            f"energy/slot {summary['energy_per_slot']:6.1f} J   uploads/slot {summary['upload_rate']:.2f}"
        )
    return results


def main(run_dir: str | Path | None = None, *, quick: bool = False, cli: bool = True) -> dict:
    """Runs both routes (``cli=False``: the Python route only) and compares the custom scenario
    with the default one (``quick``: 2 episodes of 24 slots instead of 16 of 120)."""
    run_dir = Path(run_dir) if run_dir is not None else Path(tempfile.mkdtemp(prefix="scenario-"))
    run_dir.mkdir(parents=True, exist_ok=True)
    result = {"run_dir": run_dir, "python": from_python()}
    if cli:
        result["cli"] = from_cli(run_dir / "cli")
        same = all(
            abs(result["cli"][k] - result["python"][k]) < 1e-6 * max(1.0, abs(result["python"][k]))
            for k in ("aoi", "energy_per_slot", "upload_rate", "return")
        )
        print(
            f"\nthe CLI and the Python route {'agree' if same else 'DIFFER'}: "
            f"AoI {result['cli']['aoi']:.3f} vs {result['python']['aoi']:.3f}"
        )
        result["same"] = same

    # Variants are validated copies (config.replace); an invalid field raises a ValueError.
    try:
        SystemConfig(**SCENARIO).replace(ris_positions=[[700.0, 100.0, 20.0]])
    except ValueError as error:
        print(f"rejected: {error}")

    episodes, n_slots = (2, 24) if quick else (16, 120)
    result["compare"] = compare(run_dir, episodes=episodes, n_slots=n_slots)
    print(f"\ntrajectories: {sorted(str(p) for p in run_dir.rglob('*.png'))}")
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", default=None, help="output directory (default: a temporary one)")
    parser.add_argument("--quick", action="store_true", help="compare on 2 episodes of 24 slots")
    parser.add_argument("--no-cli", action="store_true", help="skip the ris-train route")
    args = parser.parse_args()
    main(args.run_dir, quick=args.quick, cli=not args.no_cli)

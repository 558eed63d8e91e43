"""Deploy on your own layout: train one policy on random layouts, then run it, unchanged, on a
layout it never saw, with another number of devices.

1. ``ris-train +experiment=generalize seed=0``: the generalist (attention over Greedy's candidate
   actions, a new random layout every training episode) with the experiment's settings;
2. ``ris-eval <run dir> env.resample_layout=false env.n_devices=12 env.device_positions=[...]``:
   the trained policy on your devices' positions (here 12 devices where it trained on 10), beside
   Greedy and Random on the same layout and episodes;
3. the same from Python: the run's checkpoint as a policy (`ris_torchrl.saved_runs.trained_policy`),
   evaluated with `ris_torchrl.evaluation.evaluate` on a `SystemConfig` of your layout.

Run ``python docs/tutorials/deploy_layout.py`` (the experiment's budget: about 20-30 minutes on one
CPU core), or ``--quick`` for the whole path in about 20 s (a few generations of small episodes:
the policy is then still Greedy's).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from ris_torchrl import checkpoint
from ris_torchrl.envs import SystemConfig
from ris_torchrl.evaluation import evaluate
from ris_torchrl.saved_runs import trained_policy

# your devices: 12 positions (x, y) in m in the 400 m x 400 m area
LAYOUT = [
    [40.0, 60.0],
    [90.0, 330.0],
    [150.0, 180.0],
    [210.0, 380.0],
    [260.0, 40.0],
    [300.0, 250.0],
    [350.0, 350.0],
    [380.0, 120.0],
    [60.0, 200.0],
    [200.0, 290.0],
    [330.0, 20.0],
    [120.0, 90.0],
]
QUICK = [
    "trainer=smoke",
    "trainer.envs=8",
    "algo.minibatch_size=64",
    "algo.epochs=1",
    "test.layouts=0",
    "test.scenarios=[]",
]
RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]
RIS_EVAL = [sys.executable, "-c", "from ris_torchrl.cli import ris_eval; ris_eval()"]


def main(out: str | Path | None = None, *, quick: bool = False) -> dict:
    """Train into ``out``/generalist, evaluate on `LAYOUT` twice (``ris-eval``, then Python);
    returns both summaries and the reference levels."""
    out = Path(out or tempfile.mkdtemp(prefix="deploy-"))
    run = out / "generalist"
    budget = QUICK if quick else []
    subprocess.run(
        [*RIS_TRAIN, "+experiment=generalize", "seed=0", *budget, "trainer.progress=false", f"hydra.run.dir={run}"],
        check=True,
    )

    # --8<-- [start:ris_eval]
    layout = ["env.resample_layout=false", f"env.n_devices={len(LAYOUT)}", f"env.device_positions={LAYOUT}"]
    subprocess.run([*RIS_EVAL, str(run), *layout, "--out", str(out / "my_layout")], check=True)
    cli = json.loads((out / "my_layout" / "summary.json").read_text())
    levels = json.loads((out / "my_layout" / "references.json").read_text())  # Greedy, Random there
    # --8<-- [end:ris_eval]

    # --8<-- [start:python]
    state, cfg = checkpoint.load(run), checkpoint.load_config(run)
    policy = trained_policy(state, cfg)  # env -> policy, for any layout and device count
    system = SystemConfig.from_config(cfg.env).replace(
        resample_layout=False, n_devices=len(LAYOUT), device_positions=LAYOUT
    )
    python, _, _ = evaluate(policy, system, cfg.trainer.eval_episodes, cfg.trainer.eval_seed)
    # --8<-- [end:python]
    for name, values in {"trained policy": python, **levels}.items():
        aoi, energy, total = values["aoi"], values["energy_per_slot"], values["return"]
        print(f"{name:>15}: AoI {aoi:6.2f}, {energy:6.1f} J/slot, return {total:8.1f}")
    return {"cli": cli, "python": python, "levels": levels, "run_dir": run}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output directory (default: a temporary one)")
    parser.add_argument("--quick", action="store_true", help="about 20 s instead of the experiment's budget")
    args = parser.parse_args()
    main(args.out, quick=args.quick)

"""Add your own method: a module and a YAML in a directory of yours, run by ``ris-train``
(one run, a sweep, a resume), reported by ``ris-report``, with no file of ris-torchrl edited.

The directory ``docs/tutorials/own_method/`` holds the two files, copied here into a project
directory of your own:

    my_project/
        candidate_dqn.py                the method: a class with the methods of ris_torchrl.method.LearningMethod
        conf/algo/candidate_dqn.yaml    its config: algo.method names the class, algo.label its display name

``ris-train`` finds the YAML on Hydra's search path (``hydra.searchpath=[file://my_project/conf]``)
and imports the class from ``PYTHONPATH``. Run ``python docs/tutorials/own_method.py`` (two seeds
of the default budget: about 5 minutes each on one core) or ``--quick`` (the whole path in
about 25 s).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from omegaconf import OmegaConf

HERE = Path(__file__).parent / "own_method"
RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]
RIS_REPORT = [sys.executable, "-c", "from ris_torchrl.report import main; main()"]
QUICK = ["trainer=smoke", "trainer.progress=false"]


def main(out: str | Path | None = None, *, quick: bool = False) -> dict:
    """Copy the method into ``out``/my_project, sweep two seeds, extend seed 0 by two
    generations, report; returns the report's rows and the resumed run's metrics."""
    out = Path(out or tempfile.mkdtemp(prefix="own-method-"))
    project = out / "my_project"
    shutil.copytree(HERE, project, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__"))
    budget = QUICK if quick else []

    # --8<-- [start:run]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(project), os.environ.get("PYTHONPATH", "")])}
    search = f"hydra.searchpath=[file://{project / 'conf'}]"  # your configs beside the package's
    sweep = out / "sweep"
    subprocess.run(
        [*RIS_TRAIN, "-m", "algo=candidate_dqn", "seed=0,1", search, f"hydra.sweep.dir={sweep}", *budget],
        env=env,
        check=True,
    )
    # --8<-- [end:run]

    # --8<-- [start:resume]
    seed0 = next(sweep.glob("*seed=0*"))
    generations = OmegaConf.load(seed0 / "config.yaml").trainer.generations + 2
    subprocess.run([*RIS_TRAIN, f"resume='{seed0}'", f"trainer.generations={generations}"], env=env, check=True)
    # --8<-- [end:resume]

    # --8<-- [start:report]
    subprocess.run([*RIS_REPORT, str(sweep), "--out", str(out / "report")], env=env, check=True)
    print((out / "report" / "results.md").read_text())
    # --8<-- [end:report]
    return {"report": out / "report", "resumed": seed0}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output directory (default: a temporary one)")
    parser.add_argument("--quick", action="store_true", help="about 25 s instead of the default budget")
    args = parser.parse_args()
    main(args.out, quick=args.quick)

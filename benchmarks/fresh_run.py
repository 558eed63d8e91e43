"""A ``ris-train`` run in a fresh process (one torch thread), for the benchmarks whose code paths
are read when torch loads (`portable.py`) or come from another tree (`versus_commit.py`)."""

from __future__ import annotations

import csv
import subprocess
import sys
import tempfile
from pathlib import Path


def metrics_rows(overrides: list[str], environment: dict[str, str] | None = None) -> list[dict[str, str]]:
    """The ``metrics.csv`` rows of ``ris-train overrides`` run in a new process (with ``environment``,
    e.g. ``PYTHONPATH`` naming the tree to import, instead of this one's) in a temporary directory."""
    run_dir = Path(tempfile.mkdtemp(prefix="bench-run-"))
    command = [str(Path(sys.executable).parent / "ris-train"), *overrides, "threads=1", "trainer.progress=false"]
    subprocess.run([*command, f"hydra.run.dir={run_dir}"], check=True, capture_output=True, env=environment)
    with (run_dir / "metrics.csv").open() as stream:
        return list(csv.DictReader(stream))

"""``ris-report --status``: how far a sweep is, read from its directory while it runs.

Each run the sweep asked for (``multirun.yaml``) is finished (``summary.json``), running (another
process holds its ``.lock``), interrupted (its files, but nobody at work: the same multirun command
continues it) or not started. The time left is estimated from the runs' wall times (finished runs,
and running ones projected from their pace: the median over the runs of the same ``algo``, else
of all), divided by the launcher's parallelism (``hydra.launcher.n_jobs`` or
``array_parallelism``; 1 for the serial launcher).
"""

from __future__ import annotations

import csv
import fcntl
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

from ..method import learns as method_learns
from ..method import method_class
from .runs import expected_runs, run_overrides, same_run, sweep_config

FINISHED, RUNNING, INTERRUPTED, NOT_STARTED = "finished", "running", "interrupted", "not started"


@dataclass
class RunStatus:
    """One run of a sweep: its overrides, state, last generation written, budget and wall time (s)."""

    overrides: dict[str, str]
    state: str
    directory: Path | None = None
    generation: int = 0
    generations: int = 0
    wall_s: float | None = None

    @property
    def name(self) -> str:
        return ",".join(f"{k}={v}" for k, v in sorted(self.overrides.items()) if not k.startswith(("+", "launcher")))


def is_locked(directory: Path) -> bool:
    """Whether a ``ris-train`` process holds the run directory's lock (tried, never kept)."""
    lock = directory / ".lock"
    if not lock.is_file():
        return False
    with lock.open("a") as stream:
        try:
            fcntl.flock(stream, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(stream, fcntl.LOCK_UN)
    return False


def generations_written(directory: Path) -> int:
    """The last generation in the run's metrics.csv (0 if none)."""
    try:
        with (directory / "metrics.csv").open() as stream:
            rows = list(csv.DictReader(stream))
    except FileNotFoundError:
        return 0
    return int(float(rows[-1]["generation"])) if rows else 0


def config_learns(config) -> bool:
    """Whether a run's config is a learner's (its budget counts): its ``algo.method`` class trains;
    a config that names no importable class here (not written yet, written before methods were
    named by class, or a user's method outside ``PYTHONPATH``) counts as a learner unless its
    ``algo.kind`` says heuristic, as configs written before 2026-12-20 do."""
    if OmegaConf.select(config, "algo.method") is not None:
        try:
            return method_learns(method_class(config.algo))
        except ValueError:
            pass
    return OmegaConf.select(config, "algo.kind") != "heuristic"


def run_status(directory: Path, overrides: dict[str, str]) -> RunStatus:
    """The state of one run directory (see the module docstring)."""
    config_file = directory / "config.yaml"
    config = OmegaConf.load(config_file) if config_file.is_file() else OmegaConf.create()
    learns = config_learns(config)
    budget = int(OmegaConf.select(config, "trainer.generations") or 0) if learns else 0
    started = directory / ".hydra" / "config.yaml"  # Hydra writes it when the job starts
    since = started.stat().st_mtime if started.is_file() else None
    if (directory / "summary.json").is_file():
        wall = (directory / "summary.json").stat().st_mtime - since if since else None
        return RunStatus(overrides, FINISHED, directory, budget, budget, wall)
    if not is_locked(directory):
        return RunStatus(overrides, INTERRUPTED, directory, generations_written(directory), budget)
    generation = generations_written(directory)
    # a running run's whole wall time, projected from its pace so far (this launch's generations)
    wall = (time.time() - since) * budget / generation if since and generation else None
    return RunStatus(overrides, RUNNING, directory, generation, budget, wall)


def sweep_status(sweep_dir: Path) -> list[RunStatus]:
    """Every run a sweep asked for, with its state, in the sweep's order."""
    files = sorted(Path(sweep_dir).glob("**/.hydra/overrides.yaml"))
    found = [(run_overrides(file), file.parent.parent) for file in files]
    statuses = []
    for asked in expected_runs(sweep_dir):
        directory = next((d for overrides, d in found if same_run(asked, overrides)), None)
        statuses.append(run_status(directory, asked) if directory else RunStatus(asked, NOT_STARTED))
    return statuses


def parallelism(sweep_dir: Path) -> int:
    """How many runs the sweep's launcher runs at once (1 unless it names a positive number)."""
    launcher = OmegaConf.select(sweep_config(sweep_dir), "hydra.launcher") or {}
    for key in ("n_jobs", "array_parallelism"):
        value = launcher.get(key)
        if isinstance(value, int) and value > 0:
            return value
    return 1


def time_left_s(statuses: list[RunStatus], parallel: int) -> float | None:
    """Seconds until the sweep ends, estimated from the wall times of the finished runs and the
    projected ones of the running runs (None before any is known)."""
    timed = [s for s in statuses if s.wall_s is not None]
    if not timed:
        return None
    left = 0.0
    for status in statuses:
        if status.state == FINISHED:
            continue
        same = [s.wall_s for s in timed if s.overrides.get("algo") == status.overrides.get("algo")]
        done = status.generation / status.generations if status.generations else 0.0
        left += statistics.median(same or [s.wall_s for s in timed]) * (1.0 - done)
    return left / parallel


def format_duration(seconds: float) -> str:
    minutes = round(seconds / 60)
    return f"{minutes // 60} h {minutes % 60:02d} min" if minutes >= 60 else f"{max(minutes, 1)} min"


def status_text(sweep_dir: Path) -> str:
    """The ``ris-report --status`` printout: counts, one line per unfinished run, the time left."""
    statuses = sweep_status(sweep_dir)
    counts = {state: sum(s.state == state for s in statuses) for state in (FINISHED, RUNNING, INTERRUPTED, NOT_STARTED)}
    lines = [
        f"{sweep_dir}: {len(statuses)} run{'' if len(statuses) == 1 else 's'}: "
        + ", ".join(f"{n} {state}" for state, n in counts.items())
    ]
    for status in statuses:
        if status.state in (RUNNING, INTERRUPTED):
            lines.append(f"  {status.state:<12} {status.name}  generation {status.generation}/{status.generations}")
        elif status.state == NOT_STARTED:
            lines.append(f"  {status.state:<12} {status.name}")
    parallel = parallelism(sweep_dir)
    left = time_left_s(statuses, parallel)
    if counts[FINISHED] == len(statuses):
        lines.append("all runs finished")
    elif left is None:
        lines.append("time left: unknown until a run has written a generation or finished")
    else:
        lines.append(f"time left: about {format_duration(left)} ({parallel} at a time, from the runs' wall times)")
    if counts[INTERRUPTED]:
        lines.append("the same ris-train -m command, with this hydra.sweep.dir, continues the interrupted runs")
    return "\n".join(lines)

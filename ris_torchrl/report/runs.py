"""The runs of Hydra sweeps: which were asked for (``multirun.yaml``), which finished (``summary.json``)."""

from __future__ import annotations

import csv
import datetime
import itertools
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

SUMMARY_KEYS = ("aoi", "energy_per_slot", "upload_rate", "return")


@dataclass
class Run:
    """One finished run directory: its identifying overrides, resolved config, summary and metrics rows."""

    directory: Path
    overrides: dict[str, str]
    config: DictConfig
    summary: dict
    metrics: list[dict[str, float]] = field(default_factory=list)

    @property
    def provenance(self) -> tuple[str, str]:
        """(commit, date) of the code the run ran on: from its summary, or for runs written before
        summaries had them ``unknown`` and the date of ``summary.json``."""
        date = self.summary.get("date")
        if date is None:
            date = datetime.date.fromtimestamp((self.directory / "summary.json").stat().st_mtime).isoformat()
        return self.summary.get("commit", "unknown"), date

    @property
    def machine(self) -> str | None:
        """The CPU model and vector path the run ran on (None for runs written before summaries had it)."""
        return self.summary.get("machine")

    def value(self, path: str):
        """The resolved config value at ``path`` (e.g. ``algo.name``, ``env.z_min``)."""
        return OmegaConf.select(self.config, path)

    @cached_property
    def evaluations(self) -> dict[int, dict[str, float]]:
        """generation -> its metrics row, for the generations with an evaluation (``eval_return``)."""
        return {int(row["generation"]): row for row in self.metrics if "eval_return" in row}

    @cached_property
    def _trajectory_rows(self) -> list[dict[str, str]]:
        """The rows of ``trajectory.csv`` (evaluation episode 0), read once."""
        with (self.directory / "trajectory.csv").open() as stream:
            return list(csv.DictReader(stream))

    def trajectory(self) -> tuple[list[list[float]], list[int]]:
        """The evaluation episode 0 of ``trajectory.csv``: UAV positions (T + 1) x [x, y] in m from
        the start, and the uploads (T) of the slots."""
        table = self._trajectory_rows
        return [[float(r["x"]), float(r["y"])] for r in table], [int(r["uploaded"]) for r in table[1:]]

    def scheduled_distances(self) -> list[float]:
        """Evaluation episode 0: per slot, the UAV's horizontal distance (m) to the device it
        scheduled, where it uploads (after the move); empty for runs written before
        ``trajectory.csv`` had the device positions."""
        table = self._trajectory_rows[1:]
        if not table or "device_x" not in table[0]:
            return []
        return [math.dist((float(r["x"]), float(r["y"])), (float(r["device_x"]), float(r["device_y"]))) for r in table]


def common_generations(runs: list[Run]) -> list[int]:
    """The generations that every one of ``runs`` evaluated, in order."""
    return sorted(set.intersection(*[set(run.evaluations) for run in runs]))


def parse_overrides(overrides: list[str]) -> dict[str, list[str]]:
    """key -> values, as Hydra's basic sweeper expands them (a later override of a key wins)."""
    expanded: dict[str, list[str]] = {}
    for override in OverridesParser.create().parse_overrides(overrides):
        key = override.get_key_element()
        if override.is_sweep_override():
            expanded[key] = list(override.sweep_string_iterator())
        else:
            expanded[key] = [override.get_value_element_as_str()]
    return expanded


def sweep_config(sweep_dir: Path) -> DictConfig:
    """The composed config of a sweep (``multirun.yaml``, written by Hydra when the sweep starts),
    or of a run directory given on its own (its ``config.yaml``)."""
    file = Path(sweep_dir) / "multirun.yaml"
    if not file.is_file() and is_run_directory(Path(sweep_dir)):
        file = Path(sweep_dir) / "config.yaml"
    if not file.is_file():
        raise FileNotFoundError(f"{file} not found: pass the directory of a `ris-train -m` sweep or of one of its runs")
    return OmegaConf.load(file)


def is_run_directory(directory: Path) -> bool:
    """A run of a sweep given on its own: its overrides and config, no ``multirun.yaml``."""
    return not (directory / "multirun.yaml").is_file() and (directory / ".hydra" / "overrides.yaml").is_file()


def expected_runs(sweep_dir: Path) -> list[dict[str, str]]:
    """Every run the sweep asked for, as key -> value strings (the sweeper's product)."""
    hydra = OmegaConf.to_container(sweep_config(sweep_dir).hydra, resolve=False)  # "${seed}" kept as the runs keep it
    params = hydra["sweeper"].get("params") or {}
    expanded = parse_overrides([f"{key}={value}" for key, value in params.items()] + list(hydra["overrides"]["task"]))
    keys = list(expanded)
    return [dict(zip(keys, values)) for values in itertools.product(*expanded.values())]


def _read_metrics(file: Path) -> list[dict[str, float]]:
    if not file.is_file():
        return []
    with file.open() as stream:
        return [{k: float(v) for k, v in row.items() if v not in ("", None)} for row in csv.DictReader(stream)]


def run_overrides(overrides_file: Path) -> dict[str, str]:
    """key -> value of a run's ``.hydra/overrides.yaml`` (what identifies it in its sweep)."""
    return {k: v[0] for k, v in parse_overrides(list(OmegaConf.load(overrides_file))).items()}


def _load_run(directory: Path, overrides_file: Path) -> Run:
    overrides = run_overrides(overrides_file)
    summary = json.loads((directory / "summary.json").read_text())
    if not isinstance(summary, dict) or not all(isinstance(summary.get(k), (int, float)) for k in SUMMARY_KEYS):
        raise ValueError(f"summary.json lacks {', '.join(SUMMARY_KEYS)}")
    config = OmegaConf.load(directory / "config.yaml")
    return Run(directory, overrides, config, summary, _read_metrics(directory / "metrics.csv"))


def finished_runs(sweep_dir: Path) -> tuple[list[Run], dict[Path, str]]:
    """The run directories under ``sweep_dir`` that hold a ``summary.json``, and those whose
    files cannot be read (directory -> the reason, one line)."""
    runs, broken = [], {}
    for summary in sorted(Path(sweep_dir).glob("**/summary.json")):
        directory = summary.parent
        overrides_file = directory / ".hydra" / "overrides.yaml"
        if not overrides_file.is_file():  # e.g. ris-eval's <run>/eval
            continue
        try:
            runs.append(_load_run(directory, overrides_file))
        except Exception as error:  # a file cut short or edited by hand: skip the run, say why
            lines = str(error).strip().splitlines()
            broken[directory] = f"{type(error).__name__}: {lines[0] if lines else ''}"
    return runs, broken


# overrides that say how a run was launched, not what it computes
LAUNCH_KEYS = ("+experiment", "launcher", "threads", "trainer.progress")


def run_settings(overrides: dict[str, str]) -> dict[str, str]:
    """What identifies a run across sweeps: its overrides less the experiment that asked for it
    and the way it was launched (`LAUNCH_KEYS`; the same settings asked by two experiments, e.g.
    AO-IPDQN in ``compare`` and ``beat_greedy``, are one run)."""
    return {k: v for k, v in overrides.items() if k not in LAUNCH_KEYS}


def same_run(asked: dict[str, str], overrides: dict[str, str]) -> bool:
    """Whether a run of ``overrides`` is the run ``asked``, whichever experiment asked for each:
    the same settings (a run of ``seed=0`` is not one of ``algo=greedy seed=0``)."""
    return run_settings(asked) == run_settings(overrides)


def asked_runs(directory: Path) -> list[dict[str, str]]:
    """The runs a sweep asked for; a run directory given on its own (no ``multirun.yaml``) asked
    for itself."""
    if is_run_directory(directory):
        return [run_overrides(directory / ".hydra" / "overrides.yaml")]
    return expected_runs(directory)


def collect(
    sweep_dirs: list[Path],
) -> tuple[list[Run], list[dict[str, str]], list[dict[str, str]], dict[Path, str]]:
    """Finished runs of one or more sweeps or run directories, the runs they asked for that none
    has finished (or whose files cannot be read), all the runs they asked for (each once: sweeps
    run in parts, or two experiments, may ask for the same run, `same_run`), and the unreadable runs
    with the reason."""
    runs, asked, broken = [], [], {}
    for sweep_dir in sweep_dirs:
        done, unreadable = finished_runs(sweep_dir)
        broken.update(unreadable)
        asked += [run for run in asked_runs(Path(sweep_dir)) if not any(same_run(other, run) for other in asked)]
        runs += done
    missing = [run for run in asked if not any(same_run(run, other.overrides) for other in runs)]
    return runs, missing, asked, broken

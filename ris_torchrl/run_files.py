"""The files of a run directory besides its checkpoint: ``metrics.csv`` (a row per generation),
``references.json`` (the reference methods' levels on the run's scenario), the plots
``convergence.png`` and ``trajectory.png``, and ``summary.json``, written last."""

from __future__ import annotations

import csv
import io
import json
import time
from collections.abc import Callable
from pathlib import Path

from omegaconf import OmegaConf

from . import checkpoint, conf
from .envs import SystemConfig
from .evaluation import evaluate, save_trajectory
from .method import method_class
from .plotting import plot_curves
from .provenance import provenance
from .scenarios import TEST_NAME
from .schemas import TrainerSettings
from .settings import RunSettings

REPORTED = ("aoi", "energy_per_slot", "upload_rate", "return")
SUMMARY_NAME = "summary.json"  # written last: a run directory that holds it is finished
REFERENCES_NAME = "references.json"  # the levels of trainer.references on the run's scenario
TESTED = ("aoi", "energy_per_slot", "return")  # of each test scenario (test.json)


def reference_levels(system: SystemConfig, trainer: TrainerSettings, seed: int, device) -> dict[str, dict[str, float]]:
    """What ``ris-train algo=<name>`` reports on ``system`` with the run's evaluation episodes
    (``trainer.eval_episodes`` of ``trainer.eval_seed``) and ``seed``, for each name of
    ``trainer.references`` (Greedy and Random by default; about a second each on the default
    scenario): the heuristic as ``conf/algo/<name>.yaml`` defines it, its env settings (Random's
    random phases, Greedy's AO-RIS) on top of ``system``."""
    levels = {}
    for name in trainer.references:
        reference = conf.preset(name)
        changes = OmegaConf.to_container(reference.env) if "env" in reference else {}
        policy = method_class(reference.algo).from_config(reference.algo, seed)
        summary, _, _ = evaluate(policy, system.replace(**changes), trainer.eval_episodes, trainer.eval_seed, device)
        levels[name] = {key: summary[key] for key in REPORTED}
    return levels


def evaluate_test_set(run: RunSettings, make_policy: Callable, run_dir: Path) -> dict:
    """Evaluate ``make_policy`` (``env -> policy``) on every test scenario of ``run`` with the
    run's protocol (``trainer.eval_episodes`` of ``trainer.eval_seed``), beside the reference
    methods' levels there (`reference_levels`); writes ``test.json`` (scenario -> {"policy": ...,
    "greedy": ..., ...}, each with `TESTED`; the policy's also with ``decision_ms``, the
    evaluation's wall-clock ms per slot and episode) and returns it."""
    results, trainer = {}, run.trainer
    for name, system in run.test.items():
        start = time.perf_counter()
        summary, _, _ = evaluate(make_policy, system, trainer.eval_episodes, trainer.eval_seed, run.device)
        seconds = time.perf_counter() - start
        results[name] = {"policy": {key: summary[key] for key in TESTED}}
        results[name]["policy"]["decision_ms"] = 1000.0 * seconds / (system.n_slots * trainer.eval_episodes)
        levels = reference_levels(system, trainer, run.seed, run.device)
        results[name].update({ref: {key: v[key] for key in TESTED} for ref, v in levels.items()})
    checkpoint.write_text_atomic(run_dir / TEST_NAME, json.dumps(results, indent=2))
    return results


def read_levels(run_dir: Path) -> dict[str, dict[str, float]]:
    """The reference levels a run wrote (references.json), empty if it has none."""
    file = Path(run_dir) / REFERENCES_NAME
    return json.loads(file.read_text()) if file.is_file() else {}


def finish(
    run_dir: Path, name: str, summary: dict, rollout, env, history: list[dict], levels: dict | None = None
) -> dict:
    """Write metrics.csv, the plots (with the reference ``levels`` dashed, written to
    references.json) and, last, summary.json of a finished run (with the code's commit and the date)."""
    summary = {"algo": name, **summary, **provenance()}
    run_dir.mkdir(parents=True, exist_ok=True)
    write_metrics(run_dir, history)
    save_trajectory(rollout, env, run_dir / "trajectory.png", title=f"{name}: evaluation episode 0")
    if levels:
        checkpoint.write_text_atomic(run_dir / REFERENCES_NAME, json.dumps(levels, indent=2))
    evaluated = [row for row in history if "eval_aoi" in row]
    panels = {
        "return": "evaluation return",
        "aoi": "evaluation average AoI",
        "energy_per_slot": "evaluation UAV energy per slot (J)",
    }
    plot_curves(
        [row["generation"] for row in evaluated],
        {label: [row[f"eval_{key}"] for row in evaluated] for key, label in panels.items()},
        run_dir / "convergence.png",
        levels={conf.method_label(ref): [values[key] for key in panels] for ref, values in (levels or {}).items()},
    )
    checkpoint.write_text_atomic(run_dir / SUMMARY_NAME, json.dumps(summary, indent=2))
    return summary


def write_metrics(run_dir: Path, history: list[dict]) -> None:
    """Rewrite metrics.csv from the whole history (columns: the union of the rows' keys)."""
    columns = list(dict.fromkeys(key for row in history for key in row))
    text = io.StringIO()
    writer = csv.DictWriter(text, columns)
    writer.writeheader()
    writer.writerows(history)
    checkpoint.write_text_atomic(run_dir / "metrics.csv", text.getvalue())


def standing(summary: dict, run_dir: Path) -> str:
    """A run's evaluation beside the reference levels of its scenario (references.json), one line each."""
    levels = read_levels(run_dir)
    lines = [f"{'':<10} {'AoI':>8} {'energy per slot (J)':>20} {'return':>10}"]
    for name, values in {"this run": summary, **{conf.method_label(k): v for k, v in levels.items()}}.items():
        lines.append(f"{name:<10} {values['aoi']:>8.2f} {values['energy_per_slot']:>20.1f} {values['return']:>10.1f}")
    return "\n".join(lines)

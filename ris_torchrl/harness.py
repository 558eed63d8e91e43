"""The run harness of ``ris-train``: everything a training loop needs around its updates.

One `TrainingRun` per run directory: it writes the config, seeds the process, keeps the metrics
(``metrics.csv`` and the TorchRL logger), shows the progress bar, evaluates the current policy on
validation and evaluation episodes and keeps the best on validation (the policy the run returns),
writes atomic checkpoints (on a schedule, on Ctrl-C, at the end), restores them for ``resume=``,
stops a diverged run, and writes the final summary and plots. The loops in ``ris_torchrl.loops``
only build their parts, collect and update.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import random
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict
from torchrl.checkpoint import GlobalRNGState
from torchrl.record.loggers import get_logger
from tqdm import tqdm

from . import checkpoint, conf
from .agents import heuristic_policy
from .envs import SystemConfig
from .evaluation import evaluate, save_trajectory
from .plotting import plot_curves
from .report.words import METHOD_NAMES
from .scenarios import evaluate_test_set
from .settings import check_settings

# ``params -> (env -> policy)``: the deterministic policy of a set of trained parameters
PolicyFactory = Callable[[dict[str, TensorDict]], Callable]
REPORTED = ("aoi", "energy_per_slot", "upload_rate", "return")
SUMMARY_NAME = "summary.json"  # written last: a run directory that holds it is finished
REFERENCES_NAME = "references.json"  # the levels of trainer.references on the run's scenario


class TrainingDiverged(RuntimeError):
    """A loss or a parameter became NaN or infinite; the last checkpoint on disk is the last good one."""


class TrainingRun:
    """One run directory of ``cfg`` (validated here, before anything is written).

    The policy a run returns is named by a dict of parameter TensorDicts, ``{"actor": ...,
    "critic": ...}``, turned into a policy by the loop's `PolicyFactory`.
    """

    def __init__(self, cfg: DictConfig, run_dir: str | Path):
        check_settings(cfg)  # every bad setting fails here, before anything is written
        self.cfg, self.algo, self.trainer = cfg, cfg.algo, cfg.trainer
        self.system = SystemConfig.from_config(cfg.env)
        self.dir = Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        checkpoint.write_text_atomic(self.dir / checkpoint.CONFIG_NAME, OmegaConf.to_yaml(cfg, resolve=True))
        random.seed(cfg.seed)  # every process RNG, though the run draws from its own generators
        np.random.seed(cfg.seed)
        torch.manual_seed(cfg.seed)
        self.start, self.history = 0, []
        self.selected = {"params": None, "val_return": float("-inf"), "generation": 0}
        self.saved_generation = None  # the generation of the checkpoint on disk
        self.progress = self.logger = None

    # --- resume ------------------------------------------------------------------------------
    def resume(self) -> dict | None:
        """The checkpoint of ``resume=`` (history and selection restored here), or None for a new run."""
        if not self.cfg.resume:
            return None
        state = checkpoint.load(self.cfg.resume)
        self.start, self.history = state["generation"], state["history"]
        self.saved_generation = self.start
        params = {"actor": state["best_actor"], "critic": state["best_critic"]}
        self.selected = {**state["selection"], "params": {k: TensorDict(v, batch_size=[]) for k, v in params.items()}}
        with self.restoring():
            GlobalRNGState().load_state_dict(state["global_rng"])
        return state

    @contextlib.contextmanager
    def restoring(self):
        """Around a loop's ``load_state_dict`` calls: a checkpoint of another config's networks or
        layout becomes one line naming the file."""
        try:
            yield
        except (KeyError, RuntimeError, TypeError, ValueError) as error:
            file = checkpoint.find_checkpoint(self.cfg.resume)
            reason = checkpoint.error_line(error)
            raise checkpoint.RunFileError(f"{file} does not fit this run's config ({reason})") from error

    # --- the loop ----------------------------------------------------------------------------
    def generations(self, state: Callable[[], dict]) -> Iterator[int]:
        """The generations left to train (numbered from 1), under a progress bar. After each, the
        checkpoint (``trainer.checkpoint_every``; loop state from ``state()``); the first Ctrl-C
        stops after the current generation with a checkpoint, a second at once."""
        self.logger = make_logger(self.cfg, self.dir)
        interrupted = install_interrupt_flag()
        total = self.trainer.generations
        self.progress = tqdm(
            initial=self.start, total=total, disable=not self.trainer.progress, desc=self.algo.name, dynamic_ncols=True
        )
        try:
            for generation in range(self.start + 1, total + 1):
                yield generation
                self.progress.update(1)
                if generation % self.trainer.checkpoint_every == 0 or interrupted.is_set():
                    self.save(generation, state())
                if interrupted.is_set():
                    print(
                        f"\ninterrupted after generation {generation}: checkpoint written to "
                        f"{self.dir / checkpoint.CHECKPOINT_NAME}; continue with resume={self.dir}",
                        file=sys.stderr,
                    )
                    raise KeyboardInterrupt
        finally:
            self.progress.close()
            signal.signal(signal.SIGINT, signal.default_int_handler)

    def evaluation_due(self, generation: int) -> bool:
        """Whether generation ``generation`` evaluates its policy (every ``trainer.eval_every``, and the last)."""
        return generation % self.trainer.eval_every == 0 or generation == self.trainer.generations

    def evaluate_and_select(self, row: dict, generation: int, make_policy: PolicyFactory, params: dict) -> None:
        """Evaluate the policy of ``params`` on the validation and the evaluation episodes into
        ``row``; keep it as the returned policy if its validation return is the best so far."""
        policy, trainer = make_policy(params), self.trainer
        validation, _, _ = evaluate(
            policy, self.system, trainer.eval_episodes, trainer.validation_seed, self.cfg.device
        )
        summary, _, _ = evaluate(policy, self.system, trainer.eval_episodes, trainer.eval_seed, self.cfg.device)
        row["val_return"] = validation["return"]
        row.update({f"eval_{k}": summary[k] for k in REPORTED})
        if validation["return"] > self.selected["val_return"]:
            self.selected = {"params": params, "val_return": validation["return"], "generation": generation}

    def record(self, row: dict, **postfix: str) -> None:
        """Append a generation's row to the history, the logger, metrics.csv and the progress bar."""
        self.history.append(row)
        self.logger.log_metrics(row, step=row["generation"])
        self.progress.set_postfix(**postfix)
        write_metrics(self.dir, self.history)

    def check_finite(self, losses: dict[str, float], parameters: Iterable[torch.Tensor], generation: int) -> None:
        """Raise `TrainingDiverged` naming the generation and the loss (or the parameters) that
        left the finite numbers; the run stops before its next checkpoint could store them."""
        bad = [name for name, value in losses.items() if not math.isfinite(value)]
        if not bad and all(torch.isfinite(p).all() for p in parameters):
            return
        what = ", ".join(f"{name}={losses[name]}" for name in bad) if bad else "a network parameter"
        file = self.dir / checkpoint.CHECKPOINT_NAME
        saved = self.saved_generation
        kept = "no checkpoint was written yet" if saved is None else f"{file} keeps generation {saved}"
        raise TrainingDiverged(
            f"training diverged at generation {generation}: {what} is not finite; {kept} "
            "(lower the learning rates or algo.reward_scale)"
        )

    def evaluate(self, make_policy: Callable, seed: int):
        """`ris_torchrl.evaluation.evaluate` on ``trainer.eval_episodes`` episodes of env seed ``seed``."""
        return evaluate(make_policy, self.system, self.trainer.eval_episodes, seed, self.cfg.device)

    # --- checkpoint and end ------------------------------------------------------------------
    def returned(self, current: dict) -> dict:
        """The parameters the run returns: the best on validation so far, else ``current``."""
        return self.selected["params"] if self.selected["params"] is not None else current

    def save(self, generation: int, state: dict) -> None:
        """Write the checkpoint atomically: the loop's ``state`` (its ``"current"`` parameters
        stand in for the returned policy until one is selected) with the history, the selection
        and the process RNGs."""
        state = dict(state)
        returned = self.returned(state.pop("current"))
        checkpoint.save_atomic(
            {
                **state,
                "generation": generation,
                "history": self.history,
                "best_actor": returned["actor"].to_dict(),
                "best_critic": returned["critic"].to_dict(),
                "selection": {"val_return": self.selected["val_return"], "generation": self.selected["generation"]},
                "global_rng": GlobalRNGState().state_dict(),  # Python, NumPy and torch
            },
            self.dir / checkpoint.CHECKPOINT_NAME,
        )
        self.saved_generation = generation

    def finish_training(self, state: dict, make_policy: PolicyFactory) -> dict:
        """The last checkpoint, then the final evaluation of the returned policy; writes the run's files."""
        self.save(self.trainer.generations, state)
        policy = make_policy(self.returned(state["current"]))
        summary, rollout, env = self.evaluate(policy, self.trainer.eval_seed)
        summary["selected_generation"] = self.selected["generation"]
        levels = reference_levels(self.cfg)
        if self.cfg.get("test"):  # the experiment's held-out test set (ris_torchrl.scenarios)
            evaluate_test_set(self.cfg, policy, reference_levels, self.dir)
        return finish(self.dir, self.algo.name, summary, rollout, env, self.history, levels)

    def evaluate_only(self, make_policy: Callable) -> dict:
        """A method that does not learn: evaluate ``make_policy`` (``env -> policy``) and write the run's files."""
        trainer, title = self.trainer, f"{self.algo.name} (evaluation)" if self.trainer.progress else None
        summary, rollout, env = evaluate(
            make_policy, self.system, trainer.eval_episodes, trainer.eval_seed, self.cfg.device, progress=title
        )
        history = [{"generation": 0, **{f"eval_{k}": v for k, v in summary.items()}}]
        return finish(self.dir, self.algo.name, summary, rollout, env, history)


def install_interrupt_flag() -> threading.Event:
    """The first Ctrl-C sets the returned flag: the run stops after the current generation and
    writes its checkpoint. A second Ctrl-C stops at once (the last checkpoint stays valid)."""
    flag = threading.Event()

    def handler(signum, frame):
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()
        print("\nCtrl-C: stopping after this generation (press again to stop now)", file=sys.stderr)

    signal.signal(signal.SIGINT, handler)
    return flag


def reference_levels(cfg: DictConfig) -> dict[str, dict[str, float]]:
    """What ``ris-train algo=<name>`` reports on the run's scenario and evaluation episodes, for
    each name of ``trainer.references`` (Greedy and Random by default; about a second each on the
    default scenario): the heuristic as ``conf/algo/<name>.yaml`` defines it, its env settings
    (Random's random phases, Greedy's AO-RIS) on top of the run's env."""
    levels = {}
    for name in cfg.trainer.references:
        preset = OmegaConf.load(Path(conf.__file__).parent / "algo" / f"{name}.yaml")
        system = SystemConfig.from_config(OmegaConf.merge(cfg.env, preset.get("env", {})))
        episodes, seed = cfg.trainer.eval_episodes, cfg.trainer.eval_seed
        summary, _, _ = evaluate(heuristic_policy(preset.algo, cfg.seed), system, episodes, seed, cfg.device)
        levels[name] = {key: summary[key] for key in REPORTED}
    return levels


def read_levels(run_dir: Path) -> dict[str, dict[str, float]]:
    """The reference levels a run wrote (references.json), empty if it has none."""
    file = Path(run_dir) / REFERENCES_NAME
    return json.loads(file.read_text()) if file.is_file() else {}


def finish(
    run_dir: Path, name: str, summary: dict, rollout, env, history: list[dict], levels: dict | None = None
) -> dict:
    """Write metrics.csv, the plots (with the reference ``levels`` dashed, written to
    references.json) and, last, summary.json of a finished run."""
    summary = {"algo": name, **summary}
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
        levels={METHOD_NAMES[ref]: [values[key] for key in panels] for ref, values in (levels or {}).items()},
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


def make_logger(cfg: DictConfig, run_dir: Path):
    """A TorchRL logger: CSV (default), TensorBoard or W&B, writing under the run directory."""
    backend = cfg.logger.backend
    kwargs = {}
    if backend == "wandb":  # TorchRL hands only wandb_kwargs to wandb.init
        kwargs["wandb_kwargs"] = {"project": cfg.logger.project, "mode": cfg.logger.get("mode", "offline")}
    return get_logger(backend, logger_name=str(run_dir / "logs"), experiment_name=cfg.algo.name, **kwargs)

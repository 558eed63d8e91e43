"""The run harness of ``ris-train``: everything a training loop needs around its updates.

One `TrainingRun` per run directory: it writes the config, seeds the process, keeps the metrics
(``metrics.csv`` and the TorchRL logger), shows the progress bar, evaluates the current policy on
validation and evaluation episodes and keeps the best on validation (the policy the run returns),
writes atomic checkpoints (on a schedule, on Ctrl-C, at the end), restores them for ``resume=``,
stops a diverged run, and has the run's files written at the end (`ris_torchrl.run_files`).
`TrainingRun.train` runs any `ris_torchrl.method.LearningMethod`; the methods in
``ris_torchrl.loops`` only build their parts, collect and update.
"""

from __future__ import annotations

import contextlib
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

from . import checkpoint
from .envs import SystemConfig
from .evaluation import evaluate
from .method import LearningMethod
from .run_files import REPORTED, finish, reference_levels, write_metrics
from .scenarios import evaluate_test_set
from .settings import check_settings

# ``params -> (env -> policy)``: the deterministic policy of a set of trained parameters
PolicyFactory = Callable[[dict[str, TensorDict]], Callable]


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
        self.state = checkpoint.RunState()  # generations done, metrics rows, the selected policy
        self.saved_generation = None  # the generation of the checkpoint on disk
        self.progress = self.logger = None

    # --- resume ------------------------------------------------------------------------------
    def resume(self) -> dict | None:
        """The checkpoint of ``resume=`` (the run's `checkpoint.RunState` restored here), or None for a new run."""
        if not self.cfg.resume:
            return None
        state = checkpoint.load(self.cfg.resume)
        self.state = checkpoint.RunState.from_checkpoint(state)
        self.saved_generation = self.state.generation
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
            initial=self.state.generation,
            total=total,
            disable=not self.trainer.progress,
            desc=self.algo.name,
            dynamic_ncols=True,
        )
        try:
            for generation in range(self.state.generation + 1, total + 1):
                yield generation
                self.state.generation = generation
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
        if validation["return"] > self.state.selected_return:
            self.state.selected_params, self.state.selected_return = params, validation["return"]
            self.state.selected_generation = generation

    def record(self, row: dict, **postfix: str) -> None:
        """Append a generation's row to the history, the logger, metrics.csv and the progress bar."""
        self.state.history.append(row)
        self.logger.log_metrics(row, step=row["generation"])
        self.progress.set_postfix(**postfix)
        write_metrics(self.dir, self.state.history)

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

    def train(self, method: LearningMethod) -> dict:
        """Train ``method`` for the generations left: its checkpoint state restored on
        ``resume=``, then per generation its training step, the divergence guard, evaluation and
        selection (`evaluation_due`), the row recorded; the final checkpoint and files."""
        resumed = self.resume()
        if resumed is not None:
            with self.restoring():
                method.load_state_dict(resumed)

        def method_state() -> dict:
            return {"current": method.current(), **method.state_dict()}

        for generation in self.generations(method_state):
            row, losses = method.train_generation(generation)
            self.check_finite(losses, method.parameters(), generation)
            if self.evaluation_due(generation):
                self.evaluate_and_select(row, generation, method.make_policy, method.current())
            self.record(row, **method.progress(row))
        return self.finish_training(method_state(), method.make_policy)

    # --- checkpoint and end ------------------------------------------------------------------
    def save(self, generation: int, state: dict) -> None:
        """Write the checkpoint of ``generation`` atomically: the method's ``state`` entries (its
        ``"current"`` parameters stand in for the returned policy until one is selected) with
        the run's `checkpoint.RunState` and the process RNGs."""
        state = dict(state)
        current = state.pop("current")
        self.state.save(self.dir / checkpoint.CHECKPOINT_NAME, generation, state, current)
        self.saved_generation = generation

    def finish_training(self, state: dict, make_policy: PolicyFactory) -> dict:
        """The last checkpoint, then the final evaluation of the returned policy; writes the run's files."""
        self.save(self.trainer.generations, state)
        policy = make_policy(self.state.returned(state["current"]))
        summary, rollout, env = self.evaluate(policy, self.trainer.eval_seed)
        summary["selected_generation"] = self.state.selected_generation
        levels = reference_levels(self.cfg)
        if self.cfg.get("test"):  # the experiment's held-out test set (ris_torchrl.scenarios)
            evaluate_test_set(self.cfg, policy, reference_levels, self.dir)
        return finish(self.dir, self.algo.name, summary, rollout, env, self.state.history, levels)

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


def make_logger(cfg: DictConfig, run_dir: Path):
    """A TorchRL logger: CSV (default), TensorBoard or W&B, writing under the run directory."""
    backend = cfg.logger.backend
    kwargs = {}
    if backend == "wandb":  # TorchRL hands only wandb_kwargs to wandb.init
        kwargs["wandb_kwargs"] = {"project": cfg.logger.project, "mode": cfg.logger.get("mode", "offline")}
    return get_logger(backend, logger_name=str(run_dir / "logs"), experiment_name=cfg.algo.name, **kwargs)

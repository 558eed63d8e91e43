"""The run harness of ``ris-train``: `TrainingRun` trains any `ris_torchrl.method.LearningMethod`
in a run directory (`ris_torchrl.run_directory.RunDirectory`) with the selection of its returned
policy (`ris_torchrl.selection.Selection`). One generation: the method collects, the harness
writes the row every method shares (the training episodes' returns, AoI, energy, the seconds of
collection and update), the method updates, the divergence guard, evaluation and selection when
due, the row recorded, the checkpoint on its schedule. Ctrl-C stops after the generation with a
checkpoint; ``resume=`` continues from it."""

from __future__ import annotations

import math
import random
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator

import numpy as np
import torch
from tensordict import TensorDictBase
from tqdm import tqdm

from .method import LearningMethod
from .run_directory import RunDirectory
from .run_files import evaluate_test_set, finish, reference_levels
from .selection import Selection
from .settings import RunSettings


class TrainingDiverged(RuntimeError):
    """A loss or a parameter became NaN or infinite; the last checkpoint on disk is the last good one."""


class TrainingRun:
    """One run of ``settings`` (`ris_torchrl.settings.run_settings`, every setting checked) in ``run_dir``."""

    def __init__(self, settings: RunSettings, run_dir):
        self.settings, self.system, self.trainer = settings, settings.system, settings.trainer
        self.directory = RunDirectory(run_dir, settings)
        self.selection = Selection(self.system, self.trainer, settings.device)
        seed_processes(settings.seed)

    def train(self, method: LearningMethod) -> dict:
        """Train ``method`` for the generations left (restored on ``resume=``); its final files and summary."""
        resumed, state = self.directory.resume(), self.directory.state
        if resumed is not None:
            with self.directory.restoring():
                method.load_state_dict(resumed)
        for generation in self.generations(method):
            row = self.generation(method, generation)
            if self.selection.due(generation):
                self.selection.select(row, generation, method.make_policy, method.current(), state)
            self.directory.record(row)
            self.progress.set_postfix(aoi=f"{row['train_aoi']:.1f}", mean=f"{row['train_return_mean']:.0f}")
        self.directory.save(self.trainer.generations, method.state_dict(), method.current())
        return self.finish(method.make_policy(state.returned(method.current())), learned=True)

    def evaluate_only(self, make_policy: Callable) -> dict:
        """A method that does not learn: evaluate ``make_policy`` (``env -> policy``) and write the run's files."""
        return self.finish(make_policy, learned=False, progress=f"{self.settings.algo.name} (evaluation)")

    def generation(self, method: LearningMethod, generation: int) -> dict:
        """One generation of ``method``: its row (the shared entries, then the method's own)."""
        tic = time.perf_counter()
        batch = method.collect()
        rollout_s = time.perf_counter() - tic
        row = {"generation": generation, "frames": generation * batch.numel(), **episodes_row(batch)}
        tic = time.perf_counter()
        logged = method.update(batch)
        row.update(rollout_s=rollout_s, update_s=time.perf_counter() - tic, **logged)
        losses = {key: value for key, value in logged.items() if key.startswith("loss")}
        check_finite(losses, method.parameters(), generation, self.directory)
        return row

    def generations(self, method: LearningMethod) -> Iterator[int]:
        """The generations left (numbered from 1) under a progress bar; after each, the checkpoint
        on ``trainer.checkpoint_every``; the first Ctrl-C stops after the current generation with
        a checkpoint, a second at once."""
        interrupted, done = install_interrupt_flag(), self.directory.state.generation
        self.progress = progress_bar(self.trainer, done, self.settings.algo.name)
        try:
            for generation in range(done + 1, self.trainer.generations + 1):
                yield generation
                self.directory.state.generation = generation
                self.progress.update(1)
                if generation % self.trainer.checkpoint_every == 0 or interrupted.is_set():
                    self.directory.save(generation, method.state_dict(), method.current())
                if interrupted.is_set():
                    print(
                        f"\ninterrupted after generation {generation}: {self.directory.resume_hint()}", file=sys.stderr
                    )
                    raise KeyboardInterrupt
        finally:
            self.progress.close()
            signal.signal(signal.SIGINT, signal.default_int_handler)

    def finish(self, make_policy: Callable, learned: bool, progress: str | None = None) -> dict:
        """Evaluate the returned policy ``make_policy`` (``env -> policy``) on the evaluation
        episodes (a learner's beside the reference levels) and on the experiment's test set;
        write the run's files. ``progress``: a progress bar's title over the slots."""
        title = progress if self.trainer.progress else None
        summary, rollout, env = self.selection.evaluate(make_policy, self.trainer.eval_seed, title)
        state, settings = self.directory.state, self.settings
        history = state.history if learned else [{"generation": 0, **{f"eval_{k}": v for k, v in summary.items()}}]
        levels = None
        if learned:  # its selection and the references beside it
            summary["selected_generation"] = state.selected_generation
            levels = reference_levels(self.system, self.trainer, settings.seed, settings.device)
        if settings.test:  # the experiment's held-out test set (ris_torchrl.scenarios)
            evaluate_test_set(settings, make_policy, self.directory.path)
        return finish(self.directory.path, settings.algo.name, summary, rollout, env, history, levels)


def seed_processes(seed: int) -> None:
    """Seed every process RNG (Python's, NumPy's, torch's), though the run draws from its own generators."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def progress_bar(trainer, done: int, title: str) -> tqdm:
    """The bar over ``trainer.generations`` (``done`` of them already; none with ``trainer.progress=false``)."""
    return tqdm(initial=done, total=trainer.generations, disable=not trainer.progress, desc=title, dynamic_ncols=True)


def episodes_row(batch: TensorDictBase) -> dict[str, float]:
    """The row's entries of a generation's training episodes (episodes, T), with exploration:
    their best and mean return (the env's reward), mean AoI and mean UAV energy per slot."""
    returns = batch["next", "reward"].reshape(batch.shape[0], -1).sum(-1)
    return {
        "train_return_max": returns.max().item(),
        "train_return_mean": returns.mean().item(),
        "train_aoi": batch["next", "aoi_mean"].mean().item(),
        "train_energy": batch["next", "uav_energy"].mean().item(),
    }


def check_finite(losses: dict[str, float], parameters: Iterable[torch.Tensor], generation: int, directory) -> None:
    """Raise `TrainingDiverged` naming the generation and the loss (or the parameters) that left
    the finite numbers; the run stops before its next checkpoint could store them."""
    bad = [name for name, value in losses.items() if not math.isfinite(value)]
    if not bad and all(torch.isfinite(p).all() for p in parameters):
        return
    what = ", ".join(f"{name}={losses[name]}" for name in bad) if bad else "a network parameter"
    saved = directory.saved_generation
    kept = "no checkpoint was written yet" if saved is None else f"{directory.checkpoint_file} keeps generation {saved}"
    raise TrainingDiverged(
        f"training diverged at generation {generation}: {what} is not finite; {kept} "
        "(lower the learning rates or algo.reward_scale)"
    )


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

"""The contract between ``ris-train``'s run harness and a method, and how a config names its method.

A method's YAML (``conf/algo/<name>.yaml``, or a user's on Hydra's search path) names its class
by dotted path in ``algo.method``, and its display name in ``algo.label``. A learning method
subclasses `LearningMethod`: it builds its parts from the settings it reads, collects a
generation's episodes and updates on them; the harness (`ris_torchrl.harness.TrainingRun`) times
those two calls, writes the row they share, evaluates, selects and checkpoints. A method that does
not learn (a heuristic, a planner) is a policy class with ``from_config(algo, seed) -> (env -> policy)``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any, ClassVar

from omegaconf import DictConfig

from .schemas import MethodSettings, TrainerSettings

if TYPE_CHECKING:  # torch stays unimported for ``ris-report --status``
    import torch
    from tensordict import TensorDict, TensorDictBase

    from .envs import SystemConfig

# ``params -> (env -> policy)``: the deterministic policy of a set of trained parameters
PolicyFactory = Callable[[dict[str, "TensorDict"]], Callable]


class LearningMethod:
    """A learner run by the harness, built from what it reads: its ``algo.*`` settings, the run's
    ``trainer.*`` settings, the system, the run's seed and torch device (each typed: the
    dataclasses `settings` and `trainer_settings` name).

    A subclass implements `policy_factory`, `collect`, `update`, `current`, `state_dict`,
    `load_state_dict` and `parameters`; the rest has defaults.
    """

    settings: ClassVar[type[MethodSettings]] = MethodSettings  # the algo.* keys, types and ranges
    trainer_settings: ClassVar[type[TrainerSettings]] = TrainerSettings  # the trainer.* keys it reads

    def __init__(self, algo, trainer, system: SystemConfig, seed: int, device: torch.device | str = "cpu"):
        self.algo, self.trainer, self.system, self.seed, self.device = algo, trainer, system, seed, device

    @classmethod
    def check_config(cls, algo, system: SystemConfig) -> None:
        """Checks across the typed ``algo.*`` settings and the system (``ValueError``, one line);
        each setting's own range is checked before."""

    @classmethod
    def runs_on_any_device_count(cls, algo) -> bool:
        """Whether a trained policy runs on another device count than the one it trained on."""
        return False

    @staticmethod
    def policy_factory(algo, env) -> PolicyFactory:
        """``params -> (env -> policy)`` without a training run: ``ris-eval``'s trained policy."""
        raise NotImplementedError

    def collect(self) -> TensorDictBase:
        """A generation's episodes, (episodes, T), the env's own rewards (the harness's row
        reads their returns, AoI and energy)."""
        raise NotImplementedError

    def update(self, batch: TensorDictBase) -> dict[str, Any]:
        """Learn from `collect`'s ``batch``: the row's entries of the method (losses named
        ``loss_*``, checked for divergence with `parameters`)."""
        raise NotImplementedError

    def current(self) -> dict[str, TensorDict]:
        """The current policy's parameters, ``{"actor": ..., "critic": ...}`` (detached copies)."""
        raise NotImplementedError

    def make_policy(self, params: dict[str, TensorDict]) -> Callable:
        """``env -> policy``: the deterministic policy of ``params``, for each evaluation env."""
        return self.policy_factory(self.algo, None)(params)

    def state_dict(self) -> dict:
        """The method's part of a checkpoint (top-level entries; ``"agent"`` among them)."""
        raise NotImplementedError

    def load_state_dict(self, state: dict) -> None:
        """Restore `state_dict`'s entries from a checkpoint, before the first generation."""
        raise NotImplementedError

    def parameters(self) -> Iterable[torch.Tensor]:
        """The trained parameters (checked for divergence)."""
        raise NotImplementedError


def method_class(algo: DictConfig) -> type:
    """The class ``algo.method`` names (``package.module.Class``, imported here)."""
    path = algo.get("method")
    allowed = "allowed the dotted path of an importable class"
    if path is None:  # e.g. the config.yaml of a run written before methods were named this way
        raise ValueError(
            f"algo.method is missing: {allowed} (the package's: ris_torchrl.loops.OffPolicyMethod, "
            "ris_torchrl.loops.HybridPPOMethod, ris_torchrl.policies.<Name>Policy)"
        )
    module, _, name = str(path).rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as error:  # no such module or attribute, no module part
        raise ValueError(f"algo.method={path!r} is invalid: {allowed} ({type(error).__name__}: {error})") from error
    if not isinstance(cls, type):
        raise ValueError(f"algo.method={path!r} is invalid: {allowed} (it names a {type(cls).__name__})")
    return cls


def learns(cls: type) -> bool:
    """Whether the method class trains (a `LearningMethod`) or only acts (``from_config``)."""
    return issubclass(cls, LearningMethod)

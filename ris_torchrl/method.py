"""The contract between ``ris-train``'s run harness and a method, and how a config names its method.

A method's YAML (``conf/algo/<name>.yaml``, or a user's on Hydra's search path) names its class
by dotted path in ``algo.method``, and its display name in ``algo.label``. A learning method is
built from its `ris_torchrl.harness.TrainingRun` (the config, the system, the seed) and trains
one generation at a time; `TrainingRun.train` runs any method with one skeleton: resume, the
generations under a progress bar, the divergence guard, evaluation and selection of the
returned policy, checkpoints, the final files. The off-policy learners
(`ris_torchrl.loops.offpolicy.OffPolicyMethod`) and hybrid PPO
(`ris_torchrl.loops.onpolicy.HybridPPOMethod`) implement it. A method that does not learn (a
heuristic, a planner) is a policy class with ``from_config(algo, seed) -> (env -> policy)``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Protocol

from omegaconf import MISSING, DictConfig

if TYPE_CHECKING:  # torch stays unimported for ``ris-report --status``
    import torch
    from tensordict import TensorDict


@dataclass
class MethodSettings:
    """The ``algo.*`` keys of every method: its name, its class, its display name. A method's
    settings dataclass adds its own fields, each typed and with its range (`ris_torchrl.rules.setting`)."""

    name: str = MISSING
    method: str = MISSING
    label: str = MISSING


class LearningMethod(Protocol):
    """What the run harness needs of a learning method (built as ``cls(run)``). Its class also
    declares ``settings`` (a `MethodSettings` dataclass: the ``algo.*`` keys, their types and
    ranges) and may define ``check_config(cfg)`` (checks across settings) and
    ``runs_on_any_device_count(algo)``."""

    settings: ClassVar[type[MethodSettings]]

    @staticmethod
    def policy_factory(algo: DictConfig, env) -> Callable:
        """``params -> (env -> policy)`` without a training run: ``ris-eval``'s trained policy."""

    def train_generation(self, generation: int) -> tuple[dict, dict[str, float]]:
        """Collect and learn for generation ``generation`` (from 1): its metrics row (with
        ``rollout_s`` and ``update_s``) and its losses (checked for divergence)."""

    def current(self) -> dict[str, TensorDict]:
        """The current policy's parameters, ``{"actor": ..., "critic": ...}`` (detached copies)."""

    def make_policy(self, params: dict[str, TensorDict]) -> Callable:
        """``env -> policy``: the deterministic policy of ``params``, for each evaluation env."""

    def state_dict(self) -> dict:
        """The method's part of a checkpoint (top-level entries; ``"agent"`` among them)."""

    def load_state_dict(self, state: dict) -> None:
        """Restore `state_dict`'s entries from a checkpoint, before the first generation."""

    def parameters(self) -> Iterable[torch.Tensor]:
        """The trained parameters (checked for divergence)."""

    def progress(self, row: dict) -> dict[str, str]:
        """The progress bar's fields for a generation's row."""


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
    return hasattr(cls, "train_generation")

"""The contract between ``ris-train``'s run harness and a learning method.

A method is built from its `ris_torchrl.harness.TrainingRun` (the config, the system, the seed)
and trains one generation at a time; `TrainingRun.train` runs any method with one skeleton:
resume, the generations under a progress bar, the divergence guard, evaluation and selection of
the returned policy, checkpoints, the final files. The off-policy learners
(`ris_torchrl.loops.offpolicy.OffPolicyMethod`) and hybrid PPO
(`ris_torchrl.loops.onpolicy.HybridPPOMethod`) implement it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Protocol

import torch
from tensordict import TensorDict


class LearningMethod(Protocol):
    """What the run harness needs of a learning method."""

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

"""Replay buffers on TorchRL's storages and samplers, with prioritised experience replay (PER)."""

from __future__ import annotations

import torch
from torchrl.data import (
    LazyTensorStorage,
    TensorDictPrioritizedReplayBuffer,
    TensorDictReplayBuffer,
)


def make_replay_buffer(
    capacity: int,
    batch_size: int,
    *,
    prioritized: bool = True,
    alpha: float = 0.6,
    beta: float = 0.4,
    eps: float = 1e-6,
    priority_key: str = "td_error",
    device: torch.device | str = "cpu",
    generator: torch.Generator | None = None,
) -> TensorDictReplayBuffer:
    """A replay buffer of ``capacity`` transitions sampling batches of ``batch_size``.

    With ``prioritized=True`` it is a ``TensorDictPrioritizedReplayBuffer``: transition i has
    priority p_i = |delta_i| + eps (Eq. 31; the losses write |delta| under ``priority_key``),
    is drawn with probability p_i^alpha / sum_j p_j^alpha (Eq. 32) and carries the importance
    weight ``priority_weight`` = (N P(i))^-beta / max_j (N P(j))^-beta (Eq. 33). New transitions
    get the largest priority seen so far; `ris_torchrl.learner.Learner` anneals beta to 1.
    Otherwise it samples uniformly. Both store tensordicts in a ``LazyTensorStorage`` on
    ``device``. Pass a seeded ``generator`` for reproducible sampling: without one the
    prioritised sampler draws from numpy's global generator on CPU.
    """
    if capacity < 1 or batch_size < 1:
        raise ValueError(f"capacity and batch_size must be >= 1, got {capacity} and {batch_size}.")
    storage = LazyTensorStorage(capacity, device=device)
    if not prioritized:
        return TensorDictReplayBuffer(storage=storage, batch_size=batch_size, generator=generator)
    if alpha < 0 or not 0 <= beta <= 1 or eps <= 0:
        raise ValueError(f"need alpha >= 0, 0 <= beta <= 1 and eps > 0, got {alpha=}, {beta=}, {eps=}.")
    return TensorDictPrioritizedReplayBuffer(
        alpha=alpha,
        beta=beta,
        eps=eps,
        priority_key=priority_key,
        storage=storage,
        batch_size=batch_size,
        generator=generator,
    )

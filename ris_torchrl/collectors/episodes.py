"""TorchRL's ``Collector`` as the learners use it: whole episodes of every env of a batched env per batch."""

from __future__ import annotations

from torchrl.collectors import Collector
from torchrl.envs import EnvBase


def episodes_collector(env: EnvBase, policy) -> Collector:
    """A ``Collector`` whose every batch is one whole episode (``env.config.n_slots`` steps) of
    each of ``env``'s batched envs, reset at each batch, endless; ``policy`` as given (no
    transform of the policy registered on the env)."""
    return Collector(
        env,
        policy,
        frames_per_batch=env.batch_size.numel() * env.config.n_slots,
        total_frames=-1,
        reset_at_each_iter=True,
        auto_register_policy_transforms=False,
    )

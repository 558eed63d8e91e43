"""The evaluation protocol shared by every method: deterministic episodes on fixed seeds."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import torch
from tensordict import TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from .envs import RISUAVEnv, SystemConfig
from .metrics import episode_metrics
from .plotting import plot_trajectory


def evaluate(make_policy: Callable[[RISUAVEnv], Callable], config: SystemConfig, episodes: int,
             seed: int) -> tuple[dict, TensorDictBase, RISUAVEnv]:
    """Roll ``episodes`` episodes (one batch, env seed ``seed``) of ``make_policy(env)`` in
    deterministic exploration mode; returns the metrics of `episode_metrics`, the rollout
    (episodes, T) and the env."""
    env = RISUAVEnv(config, batch_size=(episodes,), seed=seed)
    policy = make_policy(env)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(config.n_slots, policy, break_when_any_done=True)
    return episode_metrics(rollout), rollout, env


def save_trajectory(rollout: TensorDictBase, env: RISUAVEnv, file: str | Path, title: str) -> Path:
    """Plot the UAV path of the first episode of ``rollout`` with its uploads."""
    path = torch.cat([rollout["uav_position"][0, :1], rollout["next", "uav_position"][0]])
    return plot_trajectory(path, env.device_positions[0], env.config, file, title=title,
                           uploads=rollout["next", "uploaded"][0])

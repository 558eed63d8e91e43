"""The evaluation protocol shared by every method: deterministic episodes on fixed seeds."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import torch
from tensordict import TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type
from tqdm import tqdm

from .envs import RISUAVEnv, SystemConfig
from .plotting import plot_trajectory


def episode_summary(rollout: TensorDictBase) -> dict[str, float]:
    """Mean and standard deviation over episodes of: average AoI (1/T sum_t A[t], i.e. f1 / T),
    average UAV energy per slot (J), total UAV energy (J, f2), upload success rate (uploads per
    slot), clipped moves per episode, and the return (the rollout holds whole episodes, so the
    return is their reward sum; a ``RewardSum`` transform would give the same number)."""
    nxt = rollout["next"]
    per_episode = {
        "aoi": nxt["aoi_mean"].mean(-1),
        "energy_per_slot": nxt["uav_energy"].mean(-1),
        "energy_total": nxt["uav_energy"].sum(-1),
        "upload_rate": nxt["uploaded"].float().mean(-1),
        "clipped": nxt["clipped"].float().sum(-1),
        "return": nxt["reward"].squeeze(-1).sum(-1),
    }
    summary = {"episodes": int(per_episode["aoi"].numel())}
    for name, values in per_episode.items():
        values = values.flatten().double()
        summary[name] = values.mean().item()
        summary[f"{name}_std"] = values.std().item() if values.numel() > 1 else 0.0
        summary[f"{name}_sem"] = summary[f"{name}_std"] / math.sqrt(values.numel())
    return summary


def evaluate(
    make_policy: Callable[[RISUAVEnv], Callable],
    config: SystemConfig,
    episodes: int,
    seed: int,
    device: torch.device | str = "cpu",
    progress: str | None = None,
) -> tuple[dict, TensorDictBase, RISUAVEnv]:
    """Roll ``episodes`` episodes (one batch, env seed ``seed``, on ``device``) of
    ``make_policy(env)`` in deterministic exploration mode; returns `episode_summary`, the
    rollout (episodes, T) and the env. ``progress``: a progress bar over the slots with this
    title (for slow policies such as the rollout planner)."""
    env = RISUAVEnv(config, batch_size=(episodes,), seed=seed, device=device)
    policy = make_policy(env)
    bar = tqdm(total=config.n_slots, desc=progress, disable=progress is None, dynamic_ncols=True)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC), bar:
        rollout = env.rollout(config.n_slots, policy, break_when_any_done=True, callback=lambda *_: bar.update(1))
        bar.update(bar.total - bar.n)  # the rollout calls back after every slot but the last
    return episode_summary(rollout), rollout, env


def save_trajectory(rollout: TensorDictBase, env: RISUAVEnv, file: str | Path, title: str) -> Path:
    """Plot the UAV path of the first episode of ``rollout`` with its uploads, and write it beside
    the figure as ``<file>.csv`` (slot, x and y in m after the slot, the scheduled device, its
    position ``device_x``, ``device_y`` in m, uploaded; slot 0 is the start, with device -1)."""
    file = Path(file)
    path = torch.cat([rollout["uav_position"][0, :1], rollout["next", "uav_position"][0]]).cpu()
    uploads = rollout["next", "uploaded"][0].reshape(-1).cpu()
    actions = rollout["action", "discrete"][0].reshape(-1).long().cpu()
    scheduled = torch.cat([torch.full((1,), -1), actions])
    positions = env.device_positions[0].cpu()
    done = torch.cat([torch.zeros(1, dtype=torch.long), uploads.long()])
    file.parent.mkdir(parents=True, exist_ok=True)
    with file.with_suffix(".csv").open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["slot", "x", "y", "device", "device_x", "device_y", "uploaded"])
        for slot, ((x, y), device, up) in enumerate(zip(path.tolist(), scheduled.tolist(), done.tolist())):
            where = positions[device].tolist() if device >= 0 else ["", ""]
            writer.writerow([slot, x, y, device, *where, up])
    ris = env.ris_positions.reshape(-1, *env.ris_positions.shape[-2:])[0]
    return plot_trajectory(path, env.device_positions[0], env.config, file, title=title, uploads=uploads, ris=ris)

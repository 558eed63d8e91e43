"""Per-episode metrics (average AoI, UAV energy, uploads; docs/system-model.md) from a rollout
of shape (episodes, T)."""

from __future__ import annotations

import math

from tensordict import TensorDictBase


def episode_metrics(rollout: TensorDictBase) -> dict[str, float]:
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

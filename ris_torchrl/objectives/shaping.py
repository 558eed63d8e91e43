"""The reward the learners see (both loops): the env's reward, AoI-shaped and scaled."""

from __future__ import annotations

import torch
from omegaconf import DictConfig


def learning_reward(transitions, algo: DictConfig) -> torch.Tensor:
    """The reward the learner sees: the env's, plus (``algo.aoi_shaping``) the potential-based
    shaping gamma Phi(s') - Phi(s) with Phi = -mean AoI / (1 - gamma), times ``algo.reward_scale``.

    Potential-based shaping keeps the optimal policies of the discounted problem (Ng, Harada and
    Russell 1999). With the ``mean`` AoI reward it turns -A[t+1] into (A[t] - A[t+1]) / (1 - gamma),
    so the values lose the large state-dependent part -A / (1 - gamma) that hides the differences
    between devices. Fitness and evaluation use the env's reward.
    """
    reward = transitions["next", "reward"]
    if algo.aoi_shaping:
        before, after = transitions["aoi_mean"], transitions["next", "aoi_mean"]
        reward = reward + ((before - algo.gamma * after) / (1 - algo.gamma)).unsqueeze(-1)
    return reward * algo.reward_scale

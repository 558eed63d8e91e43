"""Non-learning policies: Random, Fixed and Greedy (the paper's baselines, section V, and Greedy)."""

from .heuristics import FixedPolicy, GreedyCandidates, GreedyPolicy, RandomPolicy, TowardDeviceRule
from .rollout import RolloutPolicy

__all__ = ["FixedPolicy", "GreedyCandidates", "GreedyPolicy", "RandomPolicy", "RolloutPolicy", "TowardDeviceRule"]

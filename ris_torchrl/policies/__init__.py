"""Non-learning policies: Random, Fixed and Greedy (the paper's baselines, section V, and Greedy)."""

from .heuristics import FixedPolicy, GreedyPolicy, RandomPolicy, TowardDeviceRule

__all__ = ["FixedPolicy", "GreedyPolicy", "RandomPolicy", "TowardDeviceRule"]

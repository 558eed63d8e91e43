"""Non-learning policies: Random, Fixed and Greedy (spec section 5)."""

from .heuristics import FixedPolicy, GreedyPolicy, RandomPolicy, TowardDeviceRule

__all__ = ["FixedPolicy", "GreedyPolicy", "RandomPolicy", "TowardDeviceRule"]

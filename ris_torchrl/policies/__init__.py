"""Non-learning policies: the paper's Random and Fixed (section V), Greedy, Greedy's candidate
actions (`GreedyCandidates`, what PPO over the candidates chooses among) and the rollout planner
over them (`RolloutPolicy`)."""

from .heuristics import FixedPolicy, GreedyCandidates, GreedyPolicy, RandomPolicy, TowardDeviceRule
from .rollout import RolloutPolicy

__all__ = ["FixedPolicy", "GreedyCandidates", "GreedyPolicy", "RandomPolicy", "RolloutPolicy", "TowardDeviceRule"]

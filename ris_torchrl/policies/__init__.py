"""Non-learning policies: the paper's Random and Fixed (section V), Greedy, the AoI index policies
Max-Weight and Whittle's index under Greedy's move and charge rules, Greedy's candidate actions
(`GreedyCandidates`, what PPO over the candidates chooses among) and the rollout planner over them
(`RolloutPolicy`)."""

from .candidates import GreedyCandidates, TowardDeviceRule
from .heuristics import FixedPolicy, GreedyPolicy, RandomPolicy
from .index import MaxWeightPolicy, WhittlePolicy
from .rollout import RolloutPolicy

__all__ = [
    "FixedPolicy",
    "GreedyCandidates",
    "GreedyPolicy",
    "MaxWeightPolicy",
    "RandomPolicy",
    "RolloutPolicy",
    "TowardDeviceRule",
    "WhittlePolicy",
]

"""The learning methods of ``ris-train``, one per family of learners, each a
`ris_torchrl.method.LearningMethod` run by `ris_torchrl.harness.TrainingRun.train` and named by
its YAML's ``algo.method``: the generational off-policy learners of the paper and hybrid PPO."""

from .offpolicy import OffPolicyMethod, policy_with_params
from .onpolicy import HybridPPOMethod, build_hppo, estimate_advantages

__all__ = [
    "HybridPPOMethod",
    "OffPolicyMethod",
    "build_hppo",
    "estimate_advantages",
    "policy_with_params",
]

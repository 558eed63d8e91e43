"""The learning methods of ``ris-train``, one per family of learners, each a
`ris_torchrl.method.LearningMethod` run by `ris_torchrl.harness.TrainingRun.train`: the
generational off-policy learners of the paper and hybrid PPO."""

from . import offpolicy, onpolicy
from .offpolicy import OffPolicyMethod, policy_with_params
from .onpolicy import HybridPPOMethod, build_hppo, estimate_advantages

# algo.kind -> the method that trains it, and -> ``(algo, env) -> (params -> (env -> policy))``
METHODS = {"pdqn": OffPolicyMethod, "pddpg": OffPolicyMethod, "dqn": OffPolicyMethod, "ppo": HybridPPOMethod}
POLICY_FACTORIES = {kind: offpolicy.policy_factory for kind in ("pdqn", "pddpg", "dqn")}
POLICY_FACTORIES["ppo"] = onpolicy.policy_factory

__all__ = [
    "METHODS",
    "POLICY_FACTORIES",
    "HybridPPOMethod",
    "OffPolicyMethod",
    "build_hppo",
    "estimate_advantages",
    "policy_with_params",
]

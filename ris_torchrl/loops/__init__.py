"""The learning methods of ``ris-train`` by the names their YAMLs give in ``algo.method``
(``ris_torchrl.loops.OffPolicyMethod``, ``ris_torchrl.loops.HybridPPOMethod``; the names every
written run's config.yaml holds): the generational off-policy learners of the paper and hybrid
PPO (`ris_torchrl.hppo`), each a `ris_torchrl.method.LearningMethod`."""

from ..hppo import HybridPPOMethod
from .offpolicy import OffPolicyMethod, policy_with_params

__all__ = ["HybridPPOMethod", "OffPolicyMethod", "policy_with_params"]

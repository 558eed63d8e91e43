"""Hybrid PPO (``algo=hppo``, ``hppo_candidates``, ``generalist``): its settings, its modules on
an env, its learning step and its loop as a `ris_torchrl.method.LearningMethod`."""

from .loop import HybridPPOMethod
from .models import HybridPPOAgent, attention_inputs, build_hppo, policy_factory
from .settings import HybridPPOSettings
from .update import estimate_advantages, ppo_update, update_input_norms

__all__ = [
    "HybridPPOAgent",
    "HybridPPOMethod",
    "HybridPPOSettings",
    "attention_inputs",
    "build_hppo",
    "estimate_advantages",
    "policy_factory",
    "ppo_update",
    "update_input_norms",
]

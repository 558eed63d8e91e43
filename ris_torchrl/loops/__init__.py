"""The training loops of ``ris-train``, one per family of learners, each run inside a
`ris_torchrl.harness.TrainingRun`."""

from .offpolicy import greedy_policy, learning_reward, policy_factory, train_offpolicy

__all__ = ["greedy_policy", "learning_reward", "policy_factory", "train_offpolicy"]

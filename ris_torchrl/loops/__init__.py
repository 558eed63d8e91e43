"""The training loops of ``ris-train``, one per family of learners, each run inside a
`ris_torchrl.harness.TrainingRun`: the generational off-policy loop of the paper's learners and
the on-policy loop of hybrid PPO."""

from . import offpolicy, onpolicy
from .offpolicy import greedy_policy, learning_reward, train_offpolicy
from .onpolicy import build_hppo, train_onpolicy

# algo.kind -> the loop that trains it, and -> ``(algo, env) -> (params -> (env -> policy))``
LOOPS = {"pdqn": train_offpolicy, "pddpg": train_offpolicy, "dqn": train_offpolicy, "ppo": train_onpolicy}
POLICY_FACTORIES = {kind: offpolicy.policy_factory for kind in ("pdqn", "pddpg", "dqn")}
POLICY_FACTORIES["ppo"] = onpolicy.policy_factory

__all__ = [
    "LOOPS",
    "POLICY_FACTORIES",
    "build_hppo",
    "greedy_policy",
    "learning_reward",
    "train_offpolicy",
    "train_onpolicy",
]

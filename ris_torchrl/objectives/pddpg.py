"""The P-DDPG loss (Hausknecht & Stone 2016), the parameterised-action DDPG baseline."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey

from .hybrid_actor_critic import HybridActorCriticLoss


class PDDPGLoss(HybridActorCriticLoss):
    """P-DDPG value and actor losses.

    The actor outputs K discrete scores and all parameters; the critic scores the whole
    (scores, parameters) vector. Value loss: ``(Q(s, a) - y)^2`` with
    ``y = r + gamma (1 - terminated) Q'(s', mu'(s'))``, importance-weighted when
    ``priority_weight`` is present, |y - Q| written to the ``priority`` key; moves the critic
    only. Actor loss: ``-Q(s, mu(s))`` through a frozen critic (importance-weighted too),
    optionally with inverting gradients on scores (bounds [-1, 1]) and parameters; moves the
    actor only.

    Build the networks with `make_pddpg_modules`. Arguments as in
    `HybridActorCriticLoss`.

    Examples:
        >>> from ris_torchrl.envs import RISUAVEnv
        >>> from ris_torchrl.modules import make_pddpg_modules
        >>> env = RISUAVEnv(batch_size=(8,))
        >>> modules = make_pddpg_modules(env.observation_spec, env.action_spec)
        >>> loss = PDDPGLoss(modules.actor, modules.critic)
        >>> loss.make_value_estimator(gamma=0.9)
        >>> out = loss(env.rollout(4, modules.policy).reshape(-1))
        >>> (out["loss_value"] + out["loss_actor"]).backward()  # each moves its own network only
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys configurable through ``set_keys``.

        Attributes:
            state_action_value: the critic's output. Defaults to ``"state_action_value"``.
            priority: where |TD error| is written. Defaults to ``"td_error"``.
            priority_weight: importance weights of a prioritised sample.
                Defaults to ``"priority_weight"``.
            reward, done, terminated: read under ``"next"``; ``terminated`` cuts the bootstrap.
        """

        state_action_value: NestedKey = "state_action_value"
        priority: NestedKey = "td_error"
        priority_weight: NestedKey = "priority_weight"
        reward: NestedKey = "reward"
        done: NestedKey = "done"
        terminated: NestedKey = "terminated"

    tensor_keys: _AcceptedKeys
    default_keys = _AcceptedKeys

    @property
    def _critic_value_key(self) -> NestedKey:
        return self.tensor_keys.state_action_value

    def _chosen_value(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        return values.squeeze(-1)

    def _greedy_value(self, values: torch.Tensor) -> torch.Tensor:
        return values.squeeze(-1)

    def _actor_objective(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        return values.squeeze(-1)

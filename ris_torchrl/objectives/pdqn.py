"""The P-DQN loss (Xiong et al. 2018), also used by MP-DQN with the multi-pass critic."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule
from tensordict.utils import NestedKey

from .hybrid_actor_critic import HybridActorCriticLoss


class PDQNLoss(HybridActorCriticLoss):
    """P-DQN value and actor losses.

    * Value loss (Eq. 34): ``(Q(s, k, x) - y)^2`` for the stored action (k, x), with
      ``y = r + gamma (1 - terminated) max_k Q'(s', k, x'(s'))`` from the target actor and
      critic, weighted by the ``priority_weight`` entry when a prioritised buffer provides it.
      |y - Q| is written to the ``priority`` key (in place) for
      ``TensorDictPrioritizedReplayBuffer.update_tensordict_priority``. Moves the critic only.
    * Actor loss (Eq. 35): ``-sum_k Q(s, k, x(s))`` through a frozen critic, importance-weighted
      like the value loss (as TorchRL's ``DDPGLoss``). Moves the actor only.
      With ``inverting_gradients=True`` the gradient with respect to x(s) is first scaled by the
      room left to the bounds (Hausknecht & Stone 2016); the reported value stays -sum_k Q.
      With ``actor_blocks="taken"`` the actor maximises Q(s, k, x(s)) of the stored action k
      only and moves only block k (an option of the reference P-DQN code: blocks are trained
      where the critic has seen them executed).

    The critic may be the joint P-DQN critic or the multi-pass one: both map (observation,
    params) to K values. Build the networks with `make_pdqn_modules`;
    the critic must read the actor's output key. Set the discount with
    ``loss.make_value_estimator(gamma=...)`` and update the targets with TorchRL's
    ``SoftUpdate`` or ``HardUpdate``.

    Args:
        actor_network: parameter actor, observation -> all parameters.
        critic_network: critic, observation and parameters -> ``action_value`` (K values).

    Keyword Args:
        actor_blocks: ``"all"`` (Eq. 35) or ``"taken"`` (see above).
        param_sizes: the block sizes (p_1, ..., p_K); needed for ``actor_blocks="taken"``.
        **kwargs: the keyword arguments of `HybridActorCriticLoss` (``loss_function``,
            ``delay_actor``, ``delay_critic``, ``inverting_gradients``, ``reduction``,
            ``use_prioritized_weights``, ``trained_params``).

    Examples:
        >>> from ris_torchrl.envs import RISUAVEnv
        >>> from ris_torchrl.modules import make_pdqn_modules
        >>> env = RISUAVEnv(batch_size=(8,))
        >>> modules = make_pdqn_modules(env.observation_spec, env.action_spec, param_sizes=env.param_sizes)
        >>> loss = PDQNLoss(modules.actor, modules.critic, inverting_gradients=True)
        >>> loss.make_value_estimator(gamma=0.9)
        >>> out = loss(env.rollout(4, modules.policy).reshape(-1))
        >>> (out["loss_value"] + out["loss_actor"]).backward()  # each moves its own network only
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys configurable through ``set_keys``.

        Attributes:
            action_discrete: the stored discrete action index.
                Defaults to ``("action", "discrete")``.
            action_value: the critic's output, K values. Defaults to ``"action_value"``.
            priority: where |TD error| is written. Defaults to ``"td_error"``.
            priority_weight: importance weights of a prioritised sample.
                Defaults to ``"priority_weight"``.
            reward, done, terminated: read under ``"next"``; ``terminated`` cuts the bootstrap.
        """

        action_discrete: NestedKey = ("action", "discrete")
        action_value: NestedKey = "action_value"
        priority: NestedKey = "td_error"
        priority_weight: NestedKey = "priority_weight"
        reward: NestedKey = "reward"
        done: NestedKey = "done"
        terminated: NestedKey = "terminated"

    tensor_keys: _AcceptedKeys
    default_keys = _AcceptedKeys

    @property
    def _critic_value_key(self) -> NestedKey:
        return self.tensor_keys.action_value

    @property
    def _stored_action_keys(self) -> list[NestedKey]:
        return [self.tensor_keys.action_discrete]

    def _chosen_value(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        action = tensordict.get(self.tensor_keys.action_discrete).reshape(values.shape[:-1])
        return values.gather(-1, action.unsqueeze(-1).long()).squeeze(-1)

    def _greedy_value(self, values: torch.Tensor) -> torch.Tensor:
        return values.max(-1).values

    def __init__(
        self,
        actor_network: TensorDictModule,
        critic_network: TensorDictModule,
        *,
        actor_blocks: str = "all",
        param_sizes: Sequence[int] | None = None,
        **kwargs: Any,
    ) -> None:
        if actor_blocks not in ("all", "taken"):
            raise ValueError(f"actor_blocks={actor_blocks!r} is invalid: allowed 'all' or 'taken'")
        if actor_blocks == "taken" and param_sizes is None:
            raise ValueError("actor_blocks='taken' needs param_sizes (the block sizes p_1, ..., p_K)")
        super().__init__(actor_network, critic_network, **kwargs)
        self.actor_blocks = actor_blocks
        if param_sizes is not None:
            owner = torch.repeat_interleave(torch.arange(len(param_sizes)), torch.tensor(list(param_sizes)))
            self.register_buffer("block_owner", owner)

    def _actor_objective(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        if self.actor_blocks == "taken":
            return self._chosen_value(values, tensordict)
        return values.sum(-1)

    def _ascent_mask(self, tensordict: TensorDictBase) -> torch.Tensor | None:
        mask = super()._ascent_mask(tensordict)
        if self.actor_blocks == "taken":
            taken = tensordict.get(self.tensor_keys.action_discrete).reshape(tensordict.batch_size).long()
            block = (self.block_owner == taken.unsqueeze(-1)).float()
            mask = block if mask is None else block * mask
        return mask

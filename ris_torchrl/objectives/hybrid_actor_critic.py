"""Shared machinery of the P-DQN and P-DDPG losses: a deterministic actor feeding a critic."""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase, TensorDictParams
from tensordict.nn import TensorDictModule, dispatch
from tensordict.utils import NestedKey, unravel_key
from torchrl.objectives.common import LossModule
from torchrl.objectives.utils import ValueEstimators, dispatch_value_estimator, distance_loss

from .inverting_gradients import invert_gradients


class HybridActorCriticLoss(LossModule):
    """Base of `PDQNLoss` and `PDDPGLoss`.

    The critic reads the actor's outputs (the stored ones in the value loss, fresh ones in the
    actor loss). Subclasses say how the critic's output becomes the value of the stored action,
    the greedy value of a state and the actor's objective.

    Args:
        actor_network: the actor, observation -> its outputs (all parameters; for P-DDPG also
            the discrete scores).
        critic_network: the critic, reading every actor output.

    Keyword Args:
        loss_function: ``"l2"``, ``"l1"`` or ``"smooth_l1"`` for the value loss.
        delay_actor: keep a target copy of the actor.
        delay_critic: keep a target copy of the critic.
        inverting_gradients: bound-aware actor gradients (needs the factory's actor).
        reduction: ``"mean"``, ``"sum"`` or ``"none"``.
        use_prioritized_weights: ``"auto"`` uses ``priority_weight`` when present.
        trained_params: boolean mask over the actor's concatenated outputs: the ones the actor
            loss moves (default all); the others keep the actor's initial output.
    """

    default_value_estimator = ValueEstimators.TD0
    SUPPORTED_VALUE_ESTIMATORS = (ValueEstimators.TD0,)
    out_keys = ["loss_actor", "loss_value", "pred_value", "target_value", "td_error"]

    actor_network: TensorDictModule
    critic_network: TensorDictModule
    actor_network_params: TensorDictParams
    critic_network_params: TensorDictParams
    target_actor_network_params: TensorDictParams
    target_critic_network_params: TensorDictParams

    def __init__(
        self,
        actor_network: TensorDictModule,
        critic_network: TensorDictModule,
        *,
        loss_function: str = "l2",
        delay_actor: bool = True,
        delay_critic: bool = True,
        inverting_gradients: bool = False,
        reduction: str = "mean",
        use_prioritized_weights: str | bool = "auto",
        trained_params: torch.Tensor | None = None,
    ) -> None:
        missing = [key for key in actor_network.out_keys if key not in critic_network.in_keys]
        if missing:
            raise ValueError(
                f"critic_network must read every actor output; it lacks {missing} "
                f"(critic in_keys: {critic_network.in_keys})."
            )
        if reduction not in ("mean", "sum", "none"):
            raise ValueError(f"reduction must be 'mean', 'sum' or 'none', got {reduction!r}.")
        super().__init__()
        self._in_keys = None
        self.loss_function = loss_function
        self.reduction = reduction
        self.use_prioritized_weights = use_prioritized_weights
        self.inverting_gradients = inverting_gradients
        if inverting_gradients:
            bounds = [getattr(actor_network.module, name, None) for name in ("low", "high")]
            if any(bound is None for bound in bounds):
                raise ValueError(
                    "inverting_gradients=True needs an actor module exposing `low` and `high` "
                    "bounds of its concatenated outputs (the factories' actors do)."
                )
            self.register_buffer("action_low", bounds[0].detach().clone())
            self.register_buffer("action_high", bounds[1].detach().clone())
        self.register_buffer(
            "trained_params", None if trained_params is None else torch.as_tensor(trained_params, dtype=torch.bool)
        )
        self.convert_to_functional(actor_network, "actor_network", create_target_params=delay_actor)
        self.convert_to_functional(critic_network, "critic_network", create_target_params=delay_critic)
        self.critic_exclusive_keys = [key for key in critic_network.in_keys if key not in actor_network.out_keys]

    # --- what the subclasses define -------------------------------------------------------
    @property
    def _critic_value_key(self) -> NestedKey:
        """The critic's output key."""
        raise NotImplementedError

    @property
    def _stored_action_keys(self) -> list[NestedKey]:
        """Stored action entries the value loss reads besides the critic's inputs."""
        return []

    def _chosen_value(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        """Value of the stored action, shape batch."""
        raise NotImplementedError

    def _greedy_value(self, values: torch.Tensor) -> torch.Tensor:
        """Value of the greedy action at the actor's parameters, shape batch."""
        raise NotImplementedError

    def _actor_objective(self, values: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        """What the actor maximises, shape batch."""
        raise NotImplementedError

    def _ascent_mask(self, tensordict: TensorDictBase) -> torch.Tensor | None:
        """Which actor outputs (batch, P) the actor loss may move; None: all."""
        return None if self.trained_params is None else self.trained_params.float()

    # --- TorchRL plumbing -----------------------------------------------------------------
    def _set_in_keys(self):
        keys = {
            unravel_key(("next", self.tensor_keys.reward)),
            unravel_key(("next", self.tensor_keys.done)),
            unravel_key(("next", self.tensor_keys.terminated)),
            *self._stored_action_keys,
            *self.actor_network.in_keys,
            *self.critic_network.in_keys,
            *[unravel_key(("next", key)) for key in self.actor_network.in_keys],
            *[unravel_key(("next", key)) for key in self.critic_exclusive_keys],
        }
        if self.use_prioritized_weights:
            keys.add(unravel_key(self.tensor_keys.priority_weight))
        self._in_keys = sorted(keys, key=str)

    @property
    def in_keys(self):
        if self._in_keys is None:
            self._set_in_keys()
        return self._in_keys

    @in_keys.setter
    def in_keys(self, values):
        self._in_keys = values

    def make_value_estimator(self, value_type: ValueEstimators = None, **hyperparams):
        """Builds the TD(0) target r + gamma (1 - terminated) V'(s'); e.g. ``gamma=0.9``."""
        value_type, hp = self._prepare_value_estimator_kwargs(value_type, **hyperparams)
        if value_type is None:
            return self
        dispatch_value_estimator(
            self,
            value_type,
            supported=self.SUPPORTED_VALUE_ESTIMATORS,
            tensor_keys={
                "reward": self.tensor_keys.reward,
                "done": self.tensor_keys.done,
                "terminated": self.tensor_keys.terminated,
            },
            value_network=None,
            **hp,
        )
        return self

    # --- the losses -----------------------------------------------------------------------
    @dispatch
    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        """Value and actor losses of a sampled batch; writes |TD error| to the priority key."""
        loss_value, metadata = self.loss_value(tensordict)
        loss_actor = self.loss_actor(tensordict)
        return TensorDict({"loss_actor": loss_actor, "loss_value": loss_value, **metadata})

    def loss_value(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        """Critic regression on the TD(0) target; gradients reach the critic only."""
        weights = self._maybe_get_priority_weight(tensordict)
        td_copy = tensordict.select(*self.critic_network.in_keys, strict=False).detach()
        self.critic_network(td_copy)  # the online parameters are the module's own
        pred_value = self._chosen_value(td_copy.get(self._critic_value_key), tensordict)
        with torch.no_grad():
            next_value = self._next_state_value(tensordict).unsqueeze(-1)
            target_value = self.value_estimator.value_estimate(tensordict, next_value=next_value).squeeze(-1)
        td_error = (pred_value - target_value).detach().abs()
        tensordict.set(self.tensor_keys.priority, td_error, inplace=True)
        loss = distance_loss(pred_value, target_value, loss_function=self.loss_function)
        loss = self._reduce_loss(loss, tensordict=tensordict, weights=weights)
        metadata = {
            "pred_value": pred_value.detach().mean(),
            "target_value": target_value.mean(),
            "td_error": td_error.mean(),
        }
        return loss, metadata

    def loss_actor(self, tensordict: TensorDictBase) -> torch.Tensor:
        """Minus the actor's objective through a frozen critic; gradients reach the actor only."""
        weights = self._maybe_get_priority_weight(tensordict)
        td_copy = tensordict.select(*self.actor_network.in_keys, *self.critic_exclusive_keys, strict=False).detach()
        self.actor_network(td_copy)
        actions = [td_copy.get(key) for key in self.actor_network.out_keys]
        mask = self._ascent_mask(tensordict)
        if self.inverting_gradients or mask is not None:
            # the critic's gradient reaches the actions only (autograd.grad on detached leaves)
            leaves = [action.detach().requires_grad_() for action in actions]
            td_copy.update(dict(zip(self.actor_network.out_keys, leaves)))
            self.critic_network(td_copy)
            objective = self._actor_objective(td_copy.get(self._critic_value_key), tensordict)
            loss = self._shaped_ascent_loss(objective, actions, leaves, mask)
        else:
            with self.critic_network_params.detach().to_module(self.critic_network, preserve_module_state=False):
                self.critic_network(td_copy)  # a frozen critic: the loss moves the actor only
            loss = -self._actor_objective(td_copy.get(self._critic_value_key), tensordict)
        return self._reduce_loss(loss, tensordict=tensordict, weights=weights)

    def _shaped_ascent_loss(self, objective, actions, leaves, mask) -> torch.Tensor:
        """Per-sample loss equal to -objective whose gradient is the ascent direction with respect
        to the actor's outputs, inverted at the bounds (``inverting_gradients``) and restricted to
        ``mask`` (when given)."""
        ascent = torch.cat(torch.autograd.grad(objective.sum(), leaves), -1)
        action = torch.cat(actions, -1)
        if self.inverting_gradients:
            ascent = invert_gradients(ascent, action.detach(), self.action_low, self.action_high)
        if mask is not None:
            ascent = ascent * mask
        surrogate = (action * ascent).sum(-1)
        return -objective.detach() - (surrogate - surrogate.detach())

    def _next_state_value(self, tensordict: TensorDictBase) -> torch.Tensor:
        """Greedy value of the next state under the target actor and critic."""
        next_td = tensordict.get("next").select(*self.actor_network.in_keys, *self.critic_exclusive_keys, strict=False)
        with self.target_actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            self.actor_network(next_td)
        with self.target_critic_network_params.to_module(self.critic_network, preserve_module_state=False):
            self.critic_network(next_td)
        return self._greedy_value(next_td.get(self._critic_value_key))

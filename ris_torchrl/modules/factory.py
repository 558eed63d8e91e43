"""Factories building the P-DQN / MP-DQN and P-DDPG TensorDict modules from an env's specs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from tensordict.nn import TensorDictModule, TensorDictSequential
from tensordict.utils import NestedKey, unravel_key
from torch import nn
from torchrl.data import Composite, TensorSpec

from .layout import HybridActionLayout
from .networks import Argmax, BoundedMLP, MultiPassQNet, ParamQNet, PDDPGActorNet, StateActionQNet


@dataclass
class PDQNModules:
    """The parts of a P-DQN agent.

    Attributes:
        actor: parameter actor x(s; theta_P), ``observation -> (action, "params")``.
        critic: Q(s, ., x; theta_Q), ``observation, (action, "params") -> action_value`` (K values).
        policy: greedy hybrid policy (Eq. 30): actor, critic, then ``argmax_k Q`` into
            ``(action, "discrete")``. Compose with ``HybridEGreedyModule`` to explore.
        layout: block sizes and bounds of the parameters.
    """

    actor: TensorDictModule
    critic: TensorDictModule
    policy: TensorDictSequential
    layout: HybridActionLayout


@dataclass
class PDDPGModules:
    """The parts of a P-DDPG agent.

    Attributes:
        actor: ``observation -> scores_key, (action, "params")``: K scores in [-1, 1], all params.
        critic: ``observation, scores_key, (action, "params") -> state_action_value``.
        policy: actor, then ``argmax`` of the scores into ``(action, "discrete")``.
        layout: block sizes and bounds of the parameters.
    """

    actor: TensorDictModule
    critic: TensorDictModule
    policy: TensorDictSequential
    layout: HybridActionLayout


def _observation_size(observation_spec: TensorSpec, observation_key: NestedKey) -> int:
    if isinstance(observation_spec, Composite):
        if observation_key not in observation_spec.keys(True):
            raise ValueError(
                f"observation_spec has no entry {observation_key!r}; "
                f"its keys are {list(observation_spec.keys(True, True))}."
            )
        observation_spec = observation_spec[observation_key]
    return observation_spec.shape[-1]


def make_pdqn_modules(
    observation_spec: TensorSpec,
    action_spec: TensorSpec,
    *,
    multipass: bool = False,
    param_sizes: Sequence[int] | None = None,
    actor_hidden_sizes: Sequence[int] = (400, 200),
    critic_hidden_sizes: Sequence[int] = (400, 200),
    activation: type[nn.Module] = nn.ReLU,
    actor_init_std: float = 1e-4,
    actor_init_params: Sequence[float] | None = None,
    observation_key: NestedKey = "observation",
    action_key: NestedKey = "action",
    action_value_key: NestedKey = "action_value",
) -> PDQNModules:
    """Builds the P-DQN (``multipass=False``) or MP-DQN (``multipass=True``) modules.

    Args:
        observation_spec: ``env.observation_spec`` (or the observation's); the last dimension is the state.
        action_spec: ``env.action_spec``, or the hybrid ``Composite(discrete, params)`` itself.
        multipass: use the multi-pass critic of MP-DQN instead of the joint P-DQN critic.
        param_sizes: (p_1, ..., p_K), e.g. ``env.param_sizes``; required with ``multipass=True``
            (that critic zeroes all blocks but one), else K equal blocks, which nothing reads.
        actor_hidden_sizes: hidden layers of the actor MLP (paper: [400, 200]).
        critic_hidden_sizes: hidden layers of the critic MLP (paper: [400, 200]).
        activation: activation class of both MLPs (paper: ReLU).
        actor_init_std: standard deviation of the actor's output-layer weights.
        actor_init_params: the actor's initial output (P entries, physical units; default mid-range).
        observation_key: tensordict key of the observation.
        action_key: root key of the hybrid action.
        action_value_key: tensordict key of the K values (the policy's argmax is Eq. 30).
    """
    if multipass and param_sizes is None:
        raise ValueError(
            "param_sizes is required with multipass=True: pass the block sizes (p_1, ..., p_K), "
            "e.g. param_sizes=env.param_sizes (the multi-pass critic zeroes all blocks but one)"
        )
    layout = HybridActionLayout.from_spec(action_spec, param_sizes, action_key)
    state_size = _observation_size(observation_spec, observation_key)
    params_key = unravel_key((action_key, "params"))
    bounds = (layout.low, layout.high)
    net = BoundedMLP(state_size, *bounds, actor_hidden_sizes, activation, actor_init_std, actor_init_params)
    actor = TensorDictModule(net, in_keys=[observation_key], out_keys=[params_key])
    q_net = (MultiPassQNet if multipass else ParamQNet)(
        state_size, layout, hidden_sizes=critic_hidden_sizes, activation=activation
    )
    critic = TensorDictModule(q_net, in_keys=[observation_key, params_key], out_keys=[action_value_key])
    greedy = TensorDictModule(Argmax(), in_keys=[action_value_key], out_keys=[unravel_key((action_key, "discrete"))])
    return PDQNModules(actor, critic, TensorDictSequential(actor, critic, greedy), layout)


def make_pddpg_modules(
    observation_spec: TensorSpec,
    action_spec: TensorSpec,
    *,
    param_sizes: Sequence[int] | None = None,
    actor_hidden_sizes: Sequence[int] = (400, 200),
    critic_hidden_sizes: Sequence[int] = (400, 200),
    activation: type[nn.Module] = nn.ReLU,
    actor_init_std: float = 1e-4,
    actor_init_params: Sequence[float] | None = None,
    observation_key: NestedKey = "observation",
    action_key: NestedKey = "action",
    scores_key: NestedKey = "action_scores",
    state_action_value_key: NestedKey = "state_action_value",
) -> PDDPGModules:
    """Builds the P-DDPG actor, critic and greedy policy (Hausknecht & Stone 2016).

    Arguments as in `make_pdqn_modules`; ``scores_key`` holds the actor's K discrete
    scores, which the critic scores together with the parameters.
    """
    layout = HybridActionLayout.from_spec(action_spec, param_sizes, action_key)
    state_size = _observation_size(observation_spec, observation_key)
    params_key = unravel_key((action_key, "params"))
    actor = TensorDictModule(
        PDDPGActorNet(
            state_size,
            layout,
            hidden_sizes=actor_hidden_sizes,
            activation=activation,
            init_std=actor_init_std,
            init_params=actor_init_params,
        ),
        in_keys=[observation_key],
        out_keys=[scores_key, params_key],
    )
    critic = TensorDictModule(
        StateActionQNet(state_size, layout, hidden_sizes=critic_hidden_sizes, activation=activation),
        in_keys=[observation_key, scores_key, params_key],
        out_keys=[state_action_value_key],
    )
    greedy = TensorDictModule(Argmax(), in_keys=[scores_key], out_keys=[unravel_key((action_key, "discrete"))])
    return PDDPGModules(actor, critic, TensorDictSequential(actor, greedy), layout)

"""Hybrid PPO's modules on one env (``algo=hppo``): the actor (an MLP over the flat observation or
attention over per-device tokens; the env's hybrid action or one of Greedy's candidates), the
value network, the collection policy and the loss (`build_hppo`), and the deterministic policy of
trained parameters (`policy_factory`)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict.nn import TensorDictSequential
from torchrl.envs import EnvBase
from torchrl.modules import ValueOperator
from torchrl.objectives import ClipPPOLoss

from .. import checkpoint
from ..envs import RISUAVEnv
from ..modules.attention import DEVICE_FEATURES, DeviceHybridNet, PointerLogits, PooledValue, Tokens
from ..modules.layout import HybridActionLayout
from ..modules.ppo import (
    ENTROPY_KEYS,
    FlatInput,
    HybridPolicyNet,
    PriorLogits,
    collection_policy,
    make_candidate_actor,
    make_hybrid_actor,
    make_value,
    normalized_input,
)
from ..policies import GreedyCandidates

VALUE_TOKENS = "value_tokens"  # the attention value's input: the device tokens of a state


@dataclass
class HybridPPOAgent:
    """Hybrid PPO's modules on one env: the actor (a ``ProbabilisticActor``), the value network,
    the whole collection policy (inputs, actor, masked log-probs or the chosen candidate), the loss,
    and ``value_inputs``: None, or (the attention network) the module writing the value's device
    tokens ``VALUE_TOKENS`` (the collection policy writes them for the states it acts on,
    `estimate_advantages` those of the next states; the minibatches reuse them)."""

    actor: torch.nn.Module
    value: torch.nn.Module
    policy: TensorDictSequential
    loss: ClipPPOLoss
    value_inputs: torch.nn.Module | None = None


def build_hppo(algo, env: EnvBase) -> HybridPPOAgent:
    """Hybrid PPO for ``env``: any env with a hybrid action spec (``algo.action=hybrid``), or a
    `RISUAVEnv` with Greedy's candidate actions (``candidates``). ``algo.network``: ``mlp`` over
    the flat observation (a `RISUAVEnv`'s slot is an input; one layout and device count), or
    ``attention`` over per-device tokens (a `RISUAVEnv`; any layout and device count,
    `ris_torchrl.modules.attention`)."""
    if algo.network == "attention":
        actor, value, inputs, layout = _attention_modules(algo, env)
    else:
        actor, value, inputs, layout = _mlp_modules(algo, env)
    entropy_coeff = algo.entropy_coeff
    if layout is not None:
        entropy_coeff = dict(zip(ENTROPY_KEYS, (algo.entropy_coeff, algo.param_entropy_coeff)))
    options = dict(
        clip_epsilon=algo.clip_epsilon,
        entropy_coeff=entropy_coeff,
        critic_coeff=algo.critic_coeff,
        normalize_advantage=True,
        loss_critic_type="l2",
    )
    loss = ClipPPOLoss(actor, value, **options)  # the hybrid actor masks its own log-probs and entropy
    # the per-token value is faster in GAE's plain loop than under vmap (2.2 s against 3.3 s a generation);
    # shifted: the value of the states and of the last next states in one call (a next state is the state
    # that follows it, the episode's reset aside), half the value passes, the same advantages bit for bit
    attention = algo.network == "attention"
    loss.make_value_estimator(gamma=algo.gamma, lmbda=algo.lmbda, deactivate_vmap=attention, shifted=True)
    value_inputs = Tokens(env, out_key=VALUE_TOKENS) if attention else None
    return HybridPPOAgent(actor, value, collection_policy(inputs, actor, layout), loss, value_inputs)


def _mlp_modules(algo, env: EnvBase):
    """Actor, value, input features and hybrid layout (None over candidates) of tanh MLPs."""
    n_slots = env.config.n_slots if isinstance(env, RISUAVEnv) else None
    observation_size = env.observation_spec["observation"].shape[-1]
    hidden, layout = list(algo.hidden_sizes), None
    candidates = GreedyCandidates(env) if algo.action == "candidates" else None
    inputs = FlatInput(n_slots, candidates)
    size = inputs.in_features(observation_size)
    norm_size = size if algo.obs_norm else None
    if candidates is not None:
        logits = PriorLogits(size, candidates.size, hidden, algo.greedy_prior)
        actor = make_candidate_actor(logits, "policy_input", norm_size)
    else:
        layout = HybridActionLayout.from_spec(env.action_spec, getattr(env, "param_sizes", None))
        net = HybridPolicyNet(size, layout, hidden, algo.init_std)
        actor = make_hybrid_actor(net, "policy_input", layout, norm_size)
    return actor, make_value(observation_size, n_slots, hidden, algo.obs_norm), inputs, layout


def _attention_modules(algo, env: EnvBase):
    """Actor, value, tokens and hybrid layout (None over candidates) of the attention networks."""
    if not isinstance(env, RISUAVEnv):
        raise ValueError("algo.network=attention needs a RISUAVEnv (its per-device tokens): allowed mlp for other envs")
    sizes = dict(dim=algo.embed_dim, heads=algo.heads, layers=algo.attention_layers)
    layout = None
    inputs = attention_inputs(env, algo.action)
    norm_size = inputs.features if algo.obs_norm else None
    if algo.action == "candidates":
        logits = PointerLogits(inputs.features, prior=algo.greedy_prior, **sizes)
        actor = make_candidate_actor(logits, "tokens", norm_size)
    else:
        layout = HybridActionLayout.from_spec(env.action_spec, env.param_sizes)
        net = DeviceHybridNet(inputs.features, init_std=algo.init_std, **sizes)
        actor = make_hybrid_actor(net, "tokens", layout, norm_size)
    pooled = PooledValue(DEVICE_FEATURES, algo.value_dim, algo.value_layers)
    value_size = DEVICE_FEATURES if algo.obs_norm else None
    value = normalized_input(pooled, VALUE_TOKENS, ["state_value"], value_size, ValueOperator)
    return actor, value, inputs, layout


def attention_inputs(env: RISUAVEnv, action: str) -> Tokens:
    """The attention policy's tokens on ``env`` (its candidates' with ``action="candidates"``, else
    its devices'), also writing the value's device tokens ``VALUE_TOKENS``."""
    return Tokens(env, GreedyCandidates(env) if action == "candidates" else None, device_key=VALUE_TOKENS)


def load_returned_networks(agent: HybridPPOAgent, run_dir) -> None:
    """Put the actor and value of the policy that the run at ``run_dir`` returned (its checkpoint's
    ``best_actor`` and ``best_critic``, input norms included) into ``agent``; `RunFileError` (one
    line) where the networks differ in shape."""
    returned = checkpoint.returned_params(checkpoint.load(run_dir))
    checkpoint.load_params(returned["actor"], agent.actor)
    checkpoint.load_params(returned["critic"], agent.value)


def policy_factory(algo, env: EnvBase | None = None):
    """``params -> (env -> policy)``: the deterministic hybrid PPO policy with the ``"actor"``
    parameters of ``params``, built for each evaluation env (its batch and layout). ``env`` is
    not needed here; it keeps the signature of `ris_torchrl.method.LearningMethod.policy_factory`."""

    def make(params: dict):
        def on(env):
            agent = build_hppo(algo, env)
            checkpoint.load_params(params["actor"], agent.actor)
            return agent.policy

        return on

    return make

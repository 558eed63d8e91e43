"""The on-policy loop of hybrid PPO (``algo=hppo``): each generation, ``trainer.envs`` whole episodes
of the stochastic policy from a TorchRL ``Collector``, GAE advantages, then ``algo.epochs``
passes of minibatch ``ClipPPOLoss`` steps (`ris_torchrl.objectives.HybridPPOLoss` for the hybrid
action)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import torch
from omegaconf import DictConfig
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.envs import EnvBase
from torchrl.modules import ValueOperator
from torchrl.objectives import ClipPPOLoss

from .. import checkpoint
from ..envs import RISUAVEnv
from ..envs.config import PHASE_CONTROLLERS
from ..harness import TrainingRun
from ..method import MethodSettings
from ..modules.attention import DEVICE_FEATURES, DeviceHybridNet, PointerLogits, PooledValue, Tokens
from ..modules.layout import HybridActionLayout
from ..modules.ppo import (
    ENTROPY_KEYS,
    FlatInput,
    HybridPolicyNet,
    PriorLogits,
    collection_policy,
    input_norms,
    make_candidate_actor,
    make_hybrid_actor,
    make_value,
    normalized_input,
)
from ..objectives import HybridPPOLoss, learning_reward
from ..policies import GreedyCandidates
from ..rules import (
    BIG,
    BOOLEAN,
    GAMMA,
    GRAD_CLIP,
    HIDDEN_SIZES,
    REWARD_SCALE,
    check,
    integer,
    integer_range,
    nullable,
    number,
    one_of,
    setting,
)

VALUE_TOKENS = "value_tokens"  # the attention value's input: the device tokens of a state


@dataclass
class HPPOParts:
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


def build_hppo(algo: DictConfig, env: EnvBase) -> HPPOParts:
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
        clip_epsilon=algo.clip_epsilon, entropy_coeff=entropy_coeff, critic_coeff=algo.critic_coeff,
        normalize_advantage=True, loss_critic_type="l2",
    )  # fmt: skip
    loss = (
        ClipPPOLoss(actor, value, **options)
        if layout is None
        else HybridPPOLoss(actor, value, layout=layout, **options)
    )
    # the per-token value is faster in GAE's plain loop than under vmap (2.2 s against 3.3 s a generation)
    loss.make_value_estimator(gamma=algo.gamma, lmbda=algo.lmbda, deactivate_vmap=algo.network == "attention")
    value_inputs = Tokens(env, out_key=VALUE_TOKENS) if algo.network == "attention" else None
    return HPPOParts(actor, value, collection_policy(inputs, actor, layout), loss, value_inputs)


def _mlp_modules(algo: DictConfig, env: EnvBase):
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


def _attention_modules(algo: DictConfig, env: EnvBase):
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


def policy_factory(algo: DictConfig, env: EnvBase | None = None):
    """``params -> (env -> policy)``: the deterministic hybrid PPO policy with the ``"actor"``
    parameters of ``params``, built for each evaluation env (its batch and layout). ``env`` is
    not needed here; it keeps the signature of `ris_torchrl.method.LearningMethod.policy_factory`."""

    def make(params: dict):
        def on(env):
            parts = build_hppo(algo, env)
            checkpoint.load_params(params["actor"], parts.actor)
            return parts.policy

        return on

    return make


def estimate_advantages(parts: HPPOParts, batch: TensorDict) -> None:
    """GAE: write ``"advantage"`` and ``"value_target"`` into ``batch`` (envs x steps), first
    the value's tokens of its next states (``parts.value_inputs``, if any, `next_state_tokens`)."""
    with torch.no_grad():
        if parts.value_inputs is not None:
            next_state_tokens(parts.value_inputs, batch)
        parts.loss.value_estimator(batch)


def next_state_tokens(tokens: Tokens, batch: TensorDict) -> None:
    """Write the tokens of ``batch``'s next states (and of its states, unless the collection
    policy wrote them): within an episode the next state of step t is the state of step t + 1,
    so only the last step's are computed when no episode ends before the last step."""
    key = tokens.out_key
    if key not in batch.keys():
        tokens(batch)
    if batch.ndim == 2 and not batch["next", "done"][:, :-1].any():
        last = tokens(batch["next"][:, -1:].select(*tokens.in_keys))[key]
        batch["next", key] = torch.cat([batch[key][:, 1:], last], 1)
    else:
        tokens(batch["next"])


def update_input_norms(parts: HPPOParts, batch: TensorDict) -> None:
    """``algo.obs_norm``: add a generation's policy and value inputs (flat inputs or tokens, one
    statistic per feature) to their norms' running statistics, after the update (so the stored
    log-probs stay those of the policy being trained)."""
    norms = input_norms(parts.actor) + input_norms(parts.value)
    states = batch.select(*parts.value.in_keys, *parts.actor.in_keys, strict=False)
    for norm in norms:
        key = norm.in_keys[0]
        if key not in states.keys():  # the MLP value's flat input, built inside the value
            parts.value.select_subsequence(out_keys=[key])(states)
        norm.update(states[key])


def ppo_update(loss: ClipPPOLoss, optimizer, data, algo: DictConfig, generator: torch.Generator) -> dict:
    """The update step of hybrid PPO on one generation's transitions (advantages already in
    ``data``): ``algo.epochs`` passes of shuffled minibatches, each one step of the summed
    clipped-surrogate, value and entropy losses with the gradient norm clipped to
    ``algo.grad_clip``. Returns the losses, entropy, KL estimate and clip fraction averaged over the steps."""
    logs = []
    for _ in range(algo.epochs):
        for index in torch.randperm(data.shape[0], generator=generator).split(algo.minibatch_size):
            out = loss(data[index])
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            optimizer.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(loss.parameters(), algo.grad_clip)
            optimizer.step()
            logs.append(out.select("loss_objective", "loss_critic", "entropy", "kl_approx", "clip_fraction").detach())
    return {key: torch.stack([log[key] for log in logs]).mean().item() for key in logs[0].keys()}


@dataclass
class HybridPPOSettings(MethodSettings):
    """``algo.*`` of hybrid PPO (``conf/algo/hppo.yaml`` and the YAMLs over it): types and ranges."""

    action: str = setting(one_of("hybrid", "candidates"))
    greedy_prior: float = setting(number(-BIG, BIG))
    train_phase: str | None = setting(nullable(one_of(*PHASE_CONTROLLERS)))
    network: str = setting(one_of("mlp", "attention"))
    hidden_sizes: list[int] = setting(HIDDEN_SIZES)
    obs_norm: bool = setting(BOOLEAN, absent=False)
    train_devices: list[int] | None = setting(nullable(integer_range(1, 4096)), absent=None)
    embed_dim: int = setting(integer(1, 4096))
    heads: int = setting(integer(1, 64))
    attention_layers: int = setting(integer(1, 16))
    value_dim: int = setting(integer(1, 4096))
    value_layers: int = setting(integer(1, 8))
    init_std: float = setting(number(0, low_open=True))
    lr: float = setting(number(0))
    anneal_lr: bool = setting(BOOLEAN)
    epochs: int = setting(integer(1, 1000))
    minibatch_size: int = setting(integer(1))
    clip_epsilon: float = setting(number(0, 1, low_open=True))
    entropy_coeff: float = setting(number(0))
    param_entropy_coeff: float = setting(number(0))
    critic_coeff: float = setting(number(0))
    grad_clip: float = setting(GRAD_CLIP)
    gamma: float = setting(GAMMA)
    lmbda: float = setting(number(0, 1))
    reward_scale: float = setting(REWARD_SCALE)
    aoi_shaping: bool = setting(BOOLEAN)


class HybridPPOMethod:
    """Hybrid PPO as a `ris_torchrl.method.LearningMethod`: one generation is ``trainer.envs``
    whole episodes of the stochastic policy (phase ``algo.train_phase``), GAE, then
    `ppo_update`; the learning rate annealed linearly to zero over the budget."""

    settings = HybridPPOSettings

    @staticmethod
    def check_config(cfg: DictConfig) -> None:
        """The checks across settings: the attention heads divide the embedding; a device-count
        range needs the network and the action that any count fits."""
        dim = cfg.algo.embed_dim
        check("algo.heads", cfg.algo.heads, (lambda heads: dim % heads == 0, f"a divisor of algo.embed_dim={dim}"))
        fits = cfg.algo.network == "attention" and cfg.algo.action == "candidates"
        allowed = "null unless algo.network=attention and algo.action=candidates"
        check("algo.train_devices", cfg.algo.train_devices, (lambda counts: counts is None or fits, allowed))

    @staticmethod
    def runs_on_any_device_count(algo: DictConfig) -> bool:
        """The attention network runs on any device count; the MLP's sizes are fixed by it."""
        return algo.network == "attention"

    policy_factory = staticmethod(policy_factory)

    def __init__(self, run: TrainingRun):
        cfg, system, algo, trainer = run.cfg, run.system, run.algo, run.trainer
        self.algo = algo
        if algo.train_devices is not None and not system.resample_layout:
            raise ValueError(
                f"algo.train_devices={list(algo.train_devices)} needs env.resample_layout=true (a layout per count)"
            )
        training = system.replace(random_start=trainer.exploring_starts, phase=algo.train_phase or system.phase)
        self.env = RISUAVEnv(training, batch_size=(trainer.envs,), device=cfg.device, seed=cfg.seed)
        self.parts = build_hppo(algo, self.env)
        self.frames_per_generation = trainer.envs * system.n_slots
        self.collector = Collector(
            self.env, self.parts.policy, frames_per_batch=self.frames_per_generation, total_frames=-1,
            reset_at_each_iter=True, auto_register_policy_transforms=False,
        )  # fmt: skip
        self.optimizer = torch.optim.Adam(self.parts.loss.parameters(), lr=algo.lr, eps=1e-5)
        self.schedule = torch.optim.lr_scheduler.LambdaLR(
            self.optimizer, lambda step: 1 - step / trainer.generations if algo.anneal_lr else 1.0
        )
        self.generator = torch.Generator().manual_seed(cfg.seed)  # minibatch order
        self.make_policy = policy_factory(algo)
        self.batches = None  # the collector's iterator, started by the first generation (after a resume)
        self.training = training

    def current(self) -> dict:
        actor, value = TensorDict.from_module(self.parts.actor).data, TensorDict.from_module(self.parts.value).data
        return {"actor": actor.clone(), "critic": value.clone()}

    def state_dict(self) -> dict:
        agent = {"loss": self.parts.loss.state_dict(), "optimizer": self.optimizer.state_dict(),
                 "schedule": self.schedule.state_dict(), "minibatch_generator": self.generator.get_state()}  # fmt: skip
        return {"agent": agent, "env_generator": self.env.generator.get_state()}

    def load_state_dict(self, state: dict) -> None:
        agent = state["agent"]
        self.parts.loss.load_state_dict(agent["loss"])
        self.optimizer.load_state_dict(agent["optimizer"])
        self.schedule.load_state_dict(agent["schedule"])
        self.generator.set_state(agent["minibatch_generator"])
        self.env.generator.set_state(state["env_generator"])

    def parameters(self):
        return self.parts.loss.parameters()

    def progress(self, row: dict) -> dict[str, str]:
        return {
            "mean": f"{row['mean_fitness']:.0f}",
            "aoi": f"{row['train_aoi']:.1f}",
            "energy": f"{row['train_energy']:.0f}",
        }

    def collect_with_drawn_device_count(self) -> tuple[TensorDict, int]:
        """``algo.train_devices``: a generation's episodes on a device count drawn uniformly from
        the range (from the training env's generator, which every such env shares), by the
        same actor through a collection policy and a ``Collector`` built for that count."""
        low, high = self.algo.train_devices
        n = int(torch.randint(low, high + 1, (), generator=self.env.generator))
        env = RISUAVEnv(self.training.replace(n_devices=n), batch_size=self.env.batch_size, device=self.env.device)
        env.generator = self.env.generator
        policy = collection_policy(attention_inputs(env, "candidates"), self.parts.actor, None)
        collector = Collector(
            env, policy, frames_per_batch=self.frames_per_generation, total_frames=-1,
            reset_at_each_iter=True, auto_register_policy_transforms=False,
        )  # fmt: skip
        batch = next(iter(collector))
        collector.shutdown()
        return batch, n

    def train_generation(self, generation: int) -> tuple[dict, dict[str, float]]:
        # collect trainer.envs whole episodes of the stochastic policy
        tic = time.perf_counter()
        if self.algo.train_devices is not None:
            batch, devices = self.collect_with_drawn_device_count()
        else:
            if self.batches is None:
                self.batches = iter(self.collector)
            batch, devices = next(self.batches), self.training.n_devices
        fitness = batch["next", "reward"].sum((-2, -1))  # episode returns (the env's reward)
        train_aoi, train_energy = batch["next", "aoi_mean"].mean().item(), batch["next", "uav_energy"].mean().item()
        batch["next", "reward"] = learning_reward(batch, self.algo)
        rollout_s = time.perf_counter() - tic

        # GAE over the episodes, then the epochs of minibatch steps
        tic = time.perf_counter()
        estimate_advantages(self.parts, batch)
        loss = self.parts.loss
        data = batch.reshape(-1).select(*loss.in_keys, "advantage", "value_target", strict=False)
        means = ppo_update(loss, self.optimizer, data, self.algo, self.generator)
        update_input_norms(self.parts, batch)
        self.schedule.step()
        update_s = time.perf_counter() - tic

        row = {
            "generation": generation,
            "frames": generation * self.frames_per_generation,
            "best_fitness": fitness.max().item(),
            "mean_fitness": fitness.mean().item(),
            "train_aoi": train_aoi,
            "train_energy": train_energy,
            "rollout_s": rollout_s,
            "update_s": update_s,
            "loss_value": means["loss_critic"],
            "loss_actor": means["loss_objective"],
            "entropy": means["entropy"],
            "kl": means["kl_approx"],
            "clip_fraction": means["clip_fraction"],
        }
        if self.algo.train_devices is not None:
            row["train_devices"] = devices
        return row, means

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
from ..harness import TrainingRun
from ..modules.attention import DeviceHybridNet, PointerLogits, PooledValue, Tokens
from ..modules.layout import HybridActionLayout
from ..modules.ppo import (
    ENTROPY_KEYS,
    HybridPolicyNet,
    PolicyInput,
    PriorLogits,
    collection_policy,
    make_candidate_actor,
    make_hybrid_actor,
    make_value,
)
from ..objectives import HybridPPOLoss
from ..policies import GreedyCandidates
from .offpolicy import learning_reward


@dataclass
class HPPOParts:
    """Hybrid PPO's modules on one env: the actor (a ``ProbabilisticActor``), the value network,
    the whole collection policy (inputs, actor, masked log-probs or the chosen candidate) and the loss."""

    actor: torch.nn.Module
    value: torch.nn.Module
    policy: TensorDictSequential
    loss: ClipPPOLoss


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
    return HPPOParts(actor, value, collection_policy(inputs, actor, layout), loss)


def _mlp_modules(algo: DictConfig, env: EnvBase):
    """Actor, value, input features and hybrid layout (None over candidates) of tanh MLPs."""
    n_slots = env.config.n_slots if isinstance(env, RISUAVEnv) else None
    observation_size = env.observation_spec["observation"].shape[-1]
    hidden, layout = list(algo.hidden_sizes), None
    if algo.action == "candidates":
        candidates = GreedyCandidates(env)
        inputs = PolicyInput(n_slots, candidates)
        logits = PriorLogits(inputs.in_features(observation_size), candidates.size, hidden, algo.greedy_prior)
        actor = make_candidate_actor(logits, "policy_input")
    else:
        layout = HybridActionLayout.from_spec(env.action_spec, getattr(env, "param_sizes", None))
        inputs = PolicyInput(n_slots)
        net = HybridPolicyNet(inputs.in_features(observation_size), layout, hidden, algo.init_std)
        actor = make_hybrid_actor(net, "policy_input", layout)
    return actor, make_value(observation_size, n_slots, hidden), inputs, layout


def _attention_modules(algo: DictConfig, env: EnvBase):
    """Actor, value, tokens and hybrid layout (None over candidates) of the attention networks."""
    if not isinstance(env, RISUAVEnv):
        raise ValueError("algo.network=attention needs a RISUAVEnv (its per-device tokens): allowed mlp for other envs")
    sizes = dict(dim=algo.embed_dim, heads=algo.heads, layers=algo.attention_layers)
    layout = None
    if algo.action == "candidates":
        inputs = Tokens(env, GreedyCandidates(env))
        actor = make_candidate_actor(PointerLogits(inputs.features, prior=algo.greedy_prior, **sizes), "tokens")
    else:
        layout = HybridActionLayout.from_spec(env.action_spec, env.param_sizes)
        inputs = Tokens(env)
        actor = make_hybrid_actor(DeviceHybridNet(inputs.features, init_std=algo.init_std, **sizes), "tokens", layout)
    value_tokens = Tokens(env, out_key="value_tokens")
    value = TensorDictSequential(
        value_tokens, ValueOperator(PooledValue(value_tokens.features, algo.value_dim), in_keys=["value_tokens"])
    )
    return actor, value, inputs, layout


def policy_factory(algo: DictConfig, env: EnvBase | None = None):
    """``params -> (env -> policy)``: the deterministic hybrid PPO policy with the ``"actor"``
    parameters of ``params``, built for each evaluation env (its batch and layout). ``env`` is
    not needed here; it keeps the signature of the off-policy factory (``POLICY_FACTORIES``)."""

    def make(params: dict):
        def on(env):
            parts = build_hppo(algo, env)
            checkpoint.load_params(params["actor"], parts.actor)
            return parts.policy

        return on

    return make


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


def train_onpolicy(run: TrainingRun) -> dict:
    """Train hybrid PPO on ``trainer.envs`` episodes per generation (phase ``algo.train_phase`` in training)."""
    cfg, system, algo, trainer = run.cfg, run.system, run.algo, run.trainer
    training = system.replace(random_start=trainer.exploring_starts, phase=algo.train_phase or system.phase)
    env = RISUAVEnv(training, batch_size=(trainer.envs,), device=cfg.device, seed=cfg.seed)
    parts = build_hppo(algo, env)
    loss, frames_per_generation = parts.loss, trainer.envs * system.n_slots
    collector = Collector(env, parts.policy, frames_per_batch=frames_per_generation, total_frames=-1,
                          reset_at_each_iter=True, auto_register_policy_transforms=False)  # fmt: skip
    optimizer = torch.optim.Adam(loss.parameters(), lr=algo.lr, eps=1e-5)
    schedule = torch.optim.lr_scheduler.LambdaLR(  # linear annealing to zero over the budget
        optimizer, lambda step: 1 - step / trainer.generations if algo.anneal_lr else 1.0
    )
    generator = torch.Generator().manual_seed(cfg.seed)  # minibatch order

    def current() -> dict:
        actor, value = TensorDict.from_module(parts.actor).data, TensorDict.from_module(parts.value).data
        return {"actor": actor.clone(), "critic": value.clone()}

    def state() -> dict:
        agent = {"loss": loss.state_dict(), "optimizer": optimizer.state_dict(), "schedule": schedule.state_dict(),
                 "minibatch_generator": generator.get_state()}  # fmt: skip
        return {"current": current(), "agent": agent, "env_generator": env.generator.get_state()}

    make_policy = policy_factory(algo)
    resumed = run.resume()
    if resumed is not None:
        with run.restoring():
            loss.load_state_dict(resumed["agent"]["loss"])
            optimizer.load_state_dict(resumed["agent"]["optimizer"])
            schedule.load_state_dict(resumed["agent"]["schedule"])
            generator.set_state(resumed["agent"]["minibatch_generator"])
            env.generator.set_state(resumed["env_generator"])

    batches = iter(collector)
    for generation in run.generations(state):
        # collect trainer.envs whole episodes of the stochastic policy
        tic = time.perf_counter()
        batch = next(batches)
        fitness = batch["next", "reward"].sum((-2, -1))  # episode returns (the env's reward)
        train_aoi, train_energy = batch["next", "aoi_mean"].mean().item(), batch["next", "uav_energy"].mean().item()
        batch["next", "reward"] = learning_reward(batch, algo)
        rollout_s = time.perf_counter() - tic

        # GAE over the episodes, then the epochs of minibatch steps
        tic = time.perf_counter()
        with torch.no_grad():
            loss.value_estimator(batch)
        data = batch.reshape(-1).select(*loss.in_keys, "advantage", "value_target", strict=False)
        means = ppo_update(loss, optimizer, data, algo, generator)
        schedule.step()
        update_s = time.perf_counter() - tic
        run.check_finite(means, loss.parameters(), generation)

        row = {
            "generation": generation,
            "frames": generation * frames_per_generation,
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
        if run.evaluation_due(generation):
            run.evaluate_and_select(row, generation, make_policy, current())
        run.record(row, mean=f"{row['mean_fitness']:.0f}", aoi=f"{train_aoi:.1f}", energy=f"{train_energy:.0f}")
    return run.finish_training(state(), make_policy)

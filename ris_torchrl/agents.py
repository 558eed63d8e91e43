"""Assemble the learning methods of the paper from their parts (spec section 5)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from omegaconf import DictConfig
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.modules import MLP, QValueModule
from torchrl.objectives import DQNLoss, SoftUpdate

from .modules import HybridEGreedyModule, make_pddpg_modules, make_pdqn_modules
from .objectives import PDDPGLoss, PDQNLoss
from .policies import FixedPolicy, GreedyPolicy, RandomPolicy, TowardDeviceRule

HEURISTICS = {"random": RandomPolicy, "fixed": FixedPolicy, "greedy": GreedyPolicy}


@dataclass
class Agent:
    """The trainable parts of one method: networks, loss, target updater, optimisers, exploration."""

    actor: TensorDictModule
    critic: TensorDictModule
    policy: TensorDictSequential  # greedy hybrid policy (Eq. 30, or argmax of the P-DDPG scores)
    exploration: HybridEGreedyModule
    loss: PDQNLoss | PDDPGLoss | DQNLoss
    target_updater: SoftUpdate
    actor_optimizer: torch.optim.Optimizer | None  # None: the actor is a fixed rule (dqn)
    critic_optimizer: torch.optim.Optimizer

    @property
    def optimizers(self) -> list[torch.optim.Optimizer]:
        """The optimisers of the trained networks."""
        return [opt for opt in (self.actor_optimizer, self.critic_optimizer) if opt is not None]

    def state_dict(self) -> dict:
        """Loss (networks and targets), exploration, optimisers: what a checkpoint needs to resume."""
        return {"loss": self.loss.state_dict(), "exploration": self.exploration.state_dict(),
                "optimizers": [opt.state_dict() for opt in self.optimizers]}

    def load_state_dict(self, state: dict) -> None:
        """Restore a `state_dict`."""
        self.loss.load_state_dict(state["loss"])
        self.exploration.load_state_dict(state["exploration"])
        for optimizer, saved in zip(self.optimizers, state["optimizers"], strict=True):
            optimizer.load_state_dict(saved)


def initial_params(algo: DictConfig, env) -> torch.Tensor | None:
    """The actor's initial output: mid-range, with every block's charging time at
    ``algo.initial_delta`` s when set (null: mid-range, the reference initialisation)."""
    if algo.initial_delta is None:
        return None
    low, high = env.block_bounds(env.config)
    block = (low + high) / 2
    block[2] = algo.initial_delta
    return block.repeat(env.config.n_devices)


def trained_params(algo: DictConfig, env) -> torch.Tensor | None:
    """Which actor outputs the actor's gradient moves: all (``algo.actor_trains: all``) or only
    the charging times (``charge``: the moves stay at the initial output, i.e. the move frame's
    rule; the GA still varies them)."""
    if algo.actor_trains == "all":
        return None
    return torch.tensor([False, False, True]).repeat(env.config.n_devices)


def build_modules(algo: DictConfig, env, actor_init_std: float = 1e-4):
    """P-DQN / MP-DQN or P-DDPG modules for ``env``'s specs with the method's network sizes."""
    sizes = dict(actor_hidden_sizes=list(algo.hidden_sizes), critic_hidden_sizes=list(algo.hidden_sizes),
                 actor_init_std=actor_init_std, actor_init_params=initial_params(algo, env))
    if algo.kind == "pddpg":
        return make_pddpg_modules(env.observation_spec, env.action_spec, **sizes)
    return make_pdqn_modules(env.observation_spec, env.action_spec, multipass=algo.multipass, **sizes)


def make_population(algo: DictConfig, env) -> list:
    """psi independently initialised actor networks; their output layers start with standard
    deviation ``algo.population_init_std`` so that the individuals behave differently."""
    return [build_modules(algo, env, algo.population_init_std).actor.module for _ in range(algo.population)]


def build_dqn_agent(algo: DictConfig, env, exploration: HybridEGreedyModule) -> Agent:
    """``algo=dqn``: TorchRL's DQN over the scheduled device; move and charging time by
    `TowardDeviceRule` (a fixed "actor" without parameters)."""
    actor = TensorDictModule(TowardDeviceRule(env), in_keys=["uav_position", "energy"],
                             out_keys=[("action", "params")])
    n = env.config.n_devices
    q_net = MLP(in_features=env.observation_spec["observation"].shape[-1], out_features=n,
                num_cells=list(algo.hidden_sizes))
    # QValueActor cannot take a nested action key in TorchRL 0.14: its parts, composed by hand
    critic = TensorDictSequential(
        TensorDictModule(q_net, in_keys=["observation"], out_keys=["action_value"]),
        QValueModule(action_space="categorical", out_keys=[("action", "discrete"), "action_value",
                                                           "chosen_action_value"]))
    loss = DQNLoss(critic, action_space="categorical", delay_value=True)
    loss.set_keys(action=("action", "discrete"))
    loss.make_value_estimator(gamma=algo.gamma)
    return Agent(actor=actor, critic=critic, policy=TensorDictSequential(actor, critic), exploration=exploration,
                 loss=loss, target_updater=SoftUpdate(loss, tau=algo.tau), actor_optimizer=None,
                 critic_optimizer=torch.optim.Adam(loss.value_network_params.values(True, True), lr=algo.critic_lr))


def build_agent(algo: DictConfig, env, anneal_frames: int) -> Agent:
    """The agent of a learning method (``algo.kind`` pdqn, pddpg or dqn) on ``env``."""
    scores_key = "action_scores" if algo.kind == "pddpg" else None
    exploration = HybridEGreedyModule(env.action_spec, algo.eps_init, algo.eps_end, max(anneal_frames, 1),
                                      param_noise_std=algo.param_noise_std, scores_key=scores_key,
                                      random_params=algo.explore_params == "uniform")
    if algo.kind == "dqn":
        return build_dqn_agent(algo, env, exploration)
    modules = build_modules(algo, env)
    if algo.kind == "pddpg":
        loss = PDDPGLoss(modules.actor, modules.critic, inverting_gradients=algo.inverting_gradients)
    else:
        loss = PDQNLoss(modules.actor, modules.critic, inverting_gradients=algo.inverting_gradients,
                        actor_blocks=algo.actor_blocks, param_sizes=modules.layout.param_sizes,
                        trained_params=trained_params(algo, env))
    loss.make_value_estimator(gamma=algo.gamma)
    return Agent(
        actor=modules.actor, critic=modules.critic, policy=modules.policy, exploration=exploration,
        loss=loss, target_updater=SoftUpdate(loss, tau=algo.tau),
        actor_optimizer=torch.optim.Adam(loss.actor_network_params.values(True, True), lr=algo.actor_lr),
        critic_optimizer=torch.optim.Adam(loss.critic_network_params.values(True, True), lr=algo.critic_lr),
    )


def update(agent: Agent, batch, grad_clip: float) -> dict[str, float]:
    """One gradient step of the value loss (Eq. 34) and the actor loss (Eq. 35), then Polyak
    targets (Eqs. 36-37). Each loss moves only its own network."""
    losses = agent.loss(batch)
    # TorchRL's DQNLoss names its (value) loss "loss" and has no actor loss
    values = {"loss_value": losses["loss_value"] if "loss_value" in losses.keys() else losses["loss"],
              "loss_actor": losses.get("loss_actor", None)}
    for optimizer in agent.optimizers:
        optimizer.zero_grad()
    sum(value for value in values.values() if value is not None).backward()
    for optimizer in agent.optimizers:
        torch.nn.utils.clip_grad_norm_([p for group in optimizer.param_groups for p in group["params"]], grad_clip)
        optimizer.step()
    agent.target_updater.step()
    return {name: float("nan") if value is None else value.item() for name, value in values.items()}

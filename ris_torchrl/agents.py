"""Assemble the learning methods of the paper from their parts (docs/agents.md)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from omegaconf import DictConfig
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.modules import MLP, QValueModule
from torchrl.objectives import DQNLoss

from .learner import Learner
from .modules import HybridEGreedyModule, make_pddpg_modules, make_pdqn_modules
from .objectives import PDDPGLoss, PDQNLoss
from .policies import TowardDeviceRule


@dataclass
class Agent:
    """One learning method's parts: the networks, the greedy policy, exploration and the learner."""

    actor: TensorDictModule
    critic: TensorDictModule
    policy: TensorDictSequential  # greedy hybrid policy (Eq. 30, or argmax of the P-DDPG scores)
    exploration: HybridEGreedyModule
    learner: Learner  # loss, optimisers, target updates and the replay buffer

    def state_dict(self) -> dict:
        """Learner and exploration: what a checkpoint needs to resume."""
        return {"learner": self.learner.state_dict(), "exploration": self.exploration.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore a `state_dict`."""
        self.learner.load_state_dict(state["learner"])
        self.exploration.load_state_dict(state["exploration"])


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
    sizes = dict(
        param_sizes=env.param_sizes,
        actor_hidden_sizes=list(algo.hidden_sizes),
        critic_hidden_sizes=list(algo.hidden_sizes),
        actor_init_std=actor_init_std,
        actor_init_params=initial_params(algo, env),
    )
    if algo.kind == "pddpg":
        return make_pddpg_modules(env.observation_spec, env.action_spec, **sizes)
    return make_pdqn_modules(env.observation_spec, env.action_spec, multipass=algo.multipass, **sizes)


def make_population(algo: DictConfig, env) -> list:
    """psi independently initialised actor networks; their output layers start with standard
    deviation ``algo.population_init_std`` so that the individuals behave differently."""
    return [build_modules(algo, env, algo.population_init_std).actor.module for _ in range(algo.population)]


def build_dqn_loss(algo: DictConfig, env) -> tuple[TensorDictModule, TensorDictSequential, DQNLoss]:
    """``algo=dqn``: TorchRL's DQN over the scheduled device; move and charging time by
    `TowardDeviceRule` (a fixed "actor" without parameters). Returns actor, critic and loss."""
    actor = TensorDictModule(TowardDeviceRule(env), in_keys=["uav_position", "energy"], out_keys=[("action", "params")])
    n = env.config.n_devices
    q_net = MLP(
        in_features=env.observation_spec["observation"].shape[-1],
        out_features=n,
        num_cells=list(algo.hidden_sizes),
        device=env.device,
    )
    # QValueActor cannot take a nested action key in TorchRL 0.14: its parts, composed by hand
    critic = TensorDictSequential(
        TensorDictModule(q_net, in_keys=["observation"], out_keys=["action_value"]),
        QValueModule(
            action_space="categorical", out_keys=[("action", "discrete"), "action_value", "chosen_action_value"]
        ),
    )
    loss = DQNLoss(critic, action_space="categorical", delay_value=True)
    loss.set_keys(action=("action", "discrete"))
    return actor, critic, loss


def build_agent(algo: DictConfig, env, buffer, *, anneal_frames: int, beta_steps: int | None = None) -> Agent:
    """The agent of a learning method (``algo.kind`` pdqn, pddpg or dqn) on ``env`` (and on its
    device), learning from ``buffer`` (beta annealed to 1 over ``beta_steps`` updates with a
    prioritised buffer)."""
    scores_key = "action_scores" if algo.kind == "pddpg" else None
    exploration = HybridEGreedyModule(
        env.action_spec,
        algo.eps_init,
        algo.eps_end,
        max(anneal_frames, 1),
        param_noise_std=algo.param_noise_std,
        scores_key=scores_key,
        random_params=algo.explore_params == "uniform",
        device=env.device,
    )
    if algo.kind == "dqn":
        actor, critic, loss = build_dqn_loss(algo, env)
        policy = TensorDictSequential(actor, critic)
    else:
        modules = build_modules(algo, env)
        actor, critic, policy = modules.actor.to(env.device), modules.critic.to(env.device), modules.policy
        if algo.kind == "pddpg":
            loss = PDDPGLoss(actor, critic, inverting_gradients=algo.inverting_gradients)
        else:
            loss = PDQNLoss(
                actor,
                critic,
                inverting_gradients=algo.inverting_gradients,
                actor_blocks=algo.actor_blocks,
                param_sizes=modules.layout.param_sizes,
                trained_params=trained_params(algo, env),
            )
    loss.to(env.device).make_value_estimator(gamma=algo.gamma)
    learner = Learner.adam(
        loss,
        buffer,
        critic_lr=algo.critic_lr,
        actor_lr=algo.actor_lr,
        tau=algo.tau,
        grad_clip=algo.grad_clip,
        beta_steps=beta_steps,
        n_steps=algo.n_steps,
    )
    return Agent(actor=actor, critic=critic, policy=policy, exploration=exploration, learner=learner)

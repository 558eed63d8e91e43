"""Assemble the learning methods of the paper from their parts (spec section 5)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from omegaconf import DictConfig
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.objectives import SoftUpdate

from .modules import HybridEGreedyModule, make_pddpg_modules, make_pdqn_modules
from .objectives import PDDPGLoss, PDQNLoss
from .policies import FixedPolicy, GreedyPolicy, RandomPolicy

HEURISTICS = {"random": RandomPolicy, "fixed": FixedPolicy, "greedy": GreedyPolicy}


@dataclass
class Agent:
    """The trainable parts of one method: networks, loss, target updater, optimisers, exploration."""

    actor: TensorDictModule
    critic: TensorDictModule
    policy: TensorDictSequential  # greedy hybrid policy (Eq. 30, or argmax of the P-DDPG scores)
    exploration: HybridEGreedyModule
    loss: PDQNLoss | PDDPGLoss
    target_updater: SoftUpdate
    actor_optimizer: torch.optim.Optimizer
    critic_optimizer: torch.optim.Optimizer

    def state_dict(self) -> dict:
        """Loss (networks and targets), exploration, optimisers: what a checkpoint needs to resume."""
        return {"loss": self.loss.state_dict(), "exploration": self.exploration.state_dict(),
                "actor_optimizer": self.actor_optimizer.state_dict(),
                "critic_optimizer": self.critic_optimizer.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore a `state_dict`."""
        self.loss.load_state_dict(state["loss"])
        self.exploration.load_state_dict(state["exploration"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])


def build_modules(algo: DictConfig, env, actor_init_std: float = 1e-4):
    """P-DQN / MP-DQN or P-DDPG modules for ``env``'s specs with the method's network sizes."""
    sizes = dict(actor_hidden_sizes=list(algo.hidden_sizes), critic_hidden_sizes=list(algo.hidden_sizes),
                 actor_init_std=actor_init_std)
    if algo.kind == "pddpg":
        return make_pddpg_modules(env.observation_spec, env.action_spec, **sizes)
    return make_pdqn_modules(env.observation_spec, env.action_spec, multipass=algo.multipass, **sizes)


def make_population(algo: DictConfig, env) -> list:
    """psi independently initialised actor networks; their output layers start with standard
    deviation ``algo.population_init_std`` so that the individuals behave differently."""
    return [build_modules(algo, env, algo.population_init_std).actor.module for _ in range(algo.population)]


def build_agent(algo: DictConfig, env, anneal_frames: int) -> Agent:
    """The agent of a learning method (``algo.kind`` pdqn or pddpg) on ``env``."""
    modules = build_modules(algo, env)
    scores_key = "action_scores" if algo.kind == "pddpg" else None
    exploration = HybridEGreedyModule(env.action_spec, algo.eps_init, algo.eps_end, max(anneal_frames, 1),
                                      param_noise_std=algo.param_noise_std, scores_key=scores_key)
    loss_class = PDDPGLoss if algo.kind == "pddpg" else PDQNLoss
    loss = loss_class(modules.actor, modules.critic, inverting_gradients=algo.inverting_gradients)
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
    agent.actor_optimizer.zero_grad()
    agent.critic_optimizer.zero_grad()
    (losses["loss_value"] + losses["loss_actor"]).backward()
    for optimizer in (agent.actor_optimizer, agent.critic_optimizer):
        torch.nn.utils.clip_grad_norm_([p for group in optimizer.param_groups for p in group["params"]], grad_clip)
        optimizer.step()
    agent.target_updater.step()
    return {"loss_value": losses["loss_value"].item(), "loss_actor": losses["loss_actor"].item()}

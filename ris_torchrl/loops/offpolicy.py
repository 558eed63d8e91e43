"""The generational off-policy loop of the paper's learners (Algorithm 1): each generation the GA
population (or ``trainer.envs`` episodes of the exploring RL policy) plays one episode into the
replay buffer, then ``trainer.updates_per_generation`` updates of the critic and the RL actor."""

from __future__ import annotations

import copy

import torch
from omegaconf import DictConfig
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential

from .. import checkpoint
from ..agents import Agent, build_agent, make_population
from ..collectors import EvolutionaryCollector, Population, actor_parameters, episodes_collector
from ..envs import RISUAVEnv
from ..method import LearningMethod
from ..objectives import learning_reward
from ..replay import make_replay_buffer
from ..rules import check
from ..schemas import ReplayTrainerSettings
from .offpolicy_settings import OffPolicySettings


def policy_with_params(agent: Agent, params: dict):
    """``env -> policy``: a copy of the agent's deterministic hybrid policy with the ``"actor"``
    and ``"critic"`` parameters of ``params`` (the critic picks the discrete action, Eq. 30;
    P-DDPG's policy has no critic: the argmax of the actor's scores picks it)."""
    copies = {}
    policy = copy.deepcopy(agent.policy, copies)  # copies: id(original) -> its copy
    for module, name in ((agent.actor, "actor"), (agent.critic, "critic")):
        if id(module) in copies:
            checkpoint.load_params(params[name], copies[id(module)].module)
    return lambda env: policy


def policy_factory(algo: DictConfig, env: RISUAVEnv):
    """``params -> (env -> policy)`` of a trained off-policy learner (for ``ris-eval``)."""
    agent = build_agent(algo, env, make_replay_buffer(1, 1, prioritized=False), anneal_frames=1)
    return lambda params: policy_with_params(agent, params)


def build_parts(algo, trainer, system, seed: int, device):
    """The training env, the agent (with its replay buffer) and the collector of an off-policy
    learner; the GA population (None without one)."""
    n_envs = algo.population + 1 if algo.population else trainer.envs
    training = system.replace(random_start=True) if trainer.exploring_starts else system
    env = RISUAVEnv(training, batch_size=(n_envs,), device=device, seed=seed)
    frames_per_generation = n_envs * system.n_slots
    buffer = make_replay_buffer(
        min(trainer.replay_capacity, trainer.generations * frames_per_generation),
        trainer.batch_size,
        prioritized=algo.prioritized,
        alpha=algo.alpha,
        beta=algo.beta,
        generator=torch.Generator().manual_seed(seed),
        device=env.device,
    )
    agent = build_agent(
        algo,
        env,
        buffer,
        anneal_frames=int(trainer.explore_fraction * trainer.generations * frames_per_generation),
        beta_steps=trainer.generations * trainer.updates_per_generation,
    )
    if not algo.population:
        return env, agent, episodes_collector(env, TensorDictSequential(agent.policy, agent.exploration)), None
    individuals = Population(
        make_population(algo, env),
        mutation_rate=algo.mutation_rate,
        mutation_scale=algo.mutation_scale,
        mutation_fraction=algo.mutation_fraction,
        seed=seed,
        device=env.device,
    )
    collector = EvolutionaryCollector(env, agent.actor, agent.critic, individuals, exploration=agent.exploration)
    return env, agent, collector, individuals


class OffPolicyMethod(LearningMethod):
    """A P-DQN, P-DDPG or DQN learner (``algo.kind``), with or without a GA population: one
    generation is every individual (or env) playing one episode (`collect`), stored with the
    learning reward, then ``trainer.updates_per_generation`` gradient steps (Eqs. 34-37) once the
    buffer holds ``trainer.learning_starts`` transitions (`update`)."""

    settings = OffPolicySettings
    trainer_settings = ReplayTrainerSettings

    @classmethod
    def check_config(cls, algo, system) -> None:
        """The checks across settings: a GA population needs a P-DQN critic; eps_end <= eps_init;
        the initial charging time within the slot."""
        t_d = system.t_d
        if algo.population and algo.kind != "pdqn":
            raise ValueError(
                f"algo.population={algo.population!r} is invalid with algo.kind={algo.kind}: allowed 0 "
                "(the GA population needs a P-DQN critic to pick the devices)"
            )
        check("algo.eps_end", algo.eps_end, (lambda v: v <= algo.eps_init, f"[0, algo.eps_init={algo.eps_init!r}]"))
        if algo.initial_delta is not None:
            check("algo.initial_delta", algo.initial_delta, (lambda v: v <= t_d, f"null or [0, env.t_d={t_d}]"))

    policy_factory = staticmethod(policy_factory)

    def __init__(self, algo, trainer, system, seed: int, device="cpu"):
        super().__init__(algo, trainer, system, seed, device)
        self.env, self.agent, self.collector, self.population = build_parts(algo, trainer, system, seed, device)
        self.batches = None  # the collector's iterator, started by the first generation (after a resume)

    def current(self) -> dict:
        """The generation's fittest actor (the RL actor without a population) and the critic."""
        actor = self.population.best if self.population else actor_parameters(self.agent.actor.module)
        return {"actor": actor, "critic": actor_parameters(self.agent.critic.module)}

    def make_policy(self, params: dict):
        return policy_with_params(self.agent, params)

    def state_dict(self) -> dict:
        collected = self.collector.state_dict() if self.population else {}
        return {
            "agent": self.agent.state_dict(),
            "collector": collected,
            "env_generator": self.env.generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.agent.load_state_dict(state["agent"])
        if self.population:
            self.collector.load_state_dict(state["collector"])
        self.env.generator.set_state(state["env_generator"])

    def parameters(self):
        return self.agent.learner.loss.parameters()

    def collect(self) -> TensorDictBase:
        """Every individual (or env) plays one episode."""
        if self.batches is None:
            self.batches = iter(self.collector)
        return next(self.batches)

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """Store ``batch`` with the learning reward, anneal epsilon, then the gradient updates of
        the RL actor and the critic (Eqs. 34-37) once the buffer is full enough."""
        learner, exploration = self.agent.learner, self.agent.exploration
        learner.store(batch, reward=learning_reward(batch, self.algo))
        exploration.step(batch.numel())
        ready = len(learner.buffer) >= self.trainer.learning_starts
        losses = learner.learn(self.trainer.updates_per_generation if ready else 0)
        return {"epsilon": exploration.eps.item(), **losses}

"""The generational off-policy loop of the paper's learners (Algorithm 1): each generation the GA
population (or ``trainer.envs`` episodes of the exploring RL policy) plays one episode into the
replay buffer, then ``trainer.updates_per_generation`` updates of the critic and the RL actor."""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

import torch
from omegaconf import DictConfig
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector

from .. import checkpoint
from ..agents import Agent, build_agent, make_population
from ..collectors import EvolutionaryCollector, Population, actor_parameters
from ..envs import RISUAVEnv
from ..harness import TrainingRun
from ..method import MethodSettings
from ..objectives import learning_reward
from ..replay import make_replay_buffer
from ..rules import (
    BOOLEAN,
    GAMMA,
    GRAD_CLIP,
    HIDDEN_SIZES,
    REWARD_SCALE,
    check,
    integer,
    nullable,
    number,
    one_of,
    setting,
)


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


def build_parts(run: TrainingRun):
    """The training env, the agent (with its replay buffer) and the collector of ``run``'s method;
    the GA population (None without one)."""
    cfg, system, algo, trainer = run.cfg, run.system, run.algo, run.trainer
    n_envs = algo.population + 1 if algo.population else trainer.envs
    training = system.replace(random_start=True) if trainer.exploring_starts else system
    env = RISUAVEnv(training, batch_size=(n_envs,), device=cfg.device, seed=cfg.seed)
    frames_per_generation = n_envs * system.n_slots
    buffer = make_replay_buffer(
        min(trainer.replay_capacity, trainer.generations * frames_per_generation),
        trainer.batch_size,
        prioritized=algo.prioritized,
        alpha=algo.alpha,
        beta=algo.beta,
        generator=torch.Generator().manual_seed(cfg.seed),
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
        policy = TensorDictSequential(agent.policy, agent.exploration)
        collector = Collector(
            env,
            policy,
            frames_per_batch=frames_per_generation,
            total_frames=-1,
            reset_at_each_iter=True,
            auto_register_policy_transforms=False,
        )
        return env, agent, collector, None
    individuals = Population(
        make_population(algo, env),
        mutation_rate=algo.mutation_rate,
        mutation_scale=algo.mutation_scale,
        mutation_fraction=algo.mutation_fraction,
        seed=cfg.seed,
        device=env.device,
    )
    collector = EvolutionaryCollector(env, agent.actor, agent.critic, individuals, exploration=agent.exploration)
    return env, agent, collector, individuals


@dataclass
class OffPolicySettings(MethodSettings):
    """``algo.*`` of the off-policy learners (``conf/algo/ipdqn.yaml`` and the YAMLs over it): types and ranges."""

    kind: str = setting(one_of("pdqn", "pddpg", "dqn"))
    population: int = setting(((lambda v: v == 0 or integer(2, 4096)[0](v)), "0 (no GA) or an integer in [2, 4096]"))
    prioritized: bool = setting(BOOLEAN)
    multipass: bool = setting(BOOLEAN)
    actor_lr: float = setting(number(0))
    critic_lr: float = setting(number(0, low_open=True))
    hidden_sizes: list[int] = setting(HIDDEN_SIZES)
    gamma: float = setting(GAMMA)
    n_steps: int = setting(integer(1, 1024))
    reward_scale: float = setting(REWARD_SCALE)
    aoi_shaping: bool = setting(BOOLEAN)
    tau: float = setting(number(0, 1, low_open=True))
    alpha: float = setting(number(0))
    beta: float = setting(number(0, 1))
    eps_init: float = setting(number(0, 1))
    eps_end: float = setting(number(0, 1))
    param_noise_std: float = setting(number(0))
    explore_params: str = setting(one_of("actor", "uniform"))
    initial_delta: float | None = setting(nullable(number(0)))
    population_init_std: float = setting(number(0, low_open=True))
    mutation_rate: float = setting(number(0, 1))
    mutation_scale: float = setting(number(0))
    mutation_fraction: float = setting(number(0, 1))
    grad_clip: float = setting(GRAD_CLIP)
    inverting_gradients: bool = setting(BOOLEAN)
    actor_trains: str = setting(one_of("charge", "all"))
    actor_blocks: str = setting(one_of("all", "taken"))


class OffPolicyMethod:
    """A P-DQN, P-DDPG or DQN learner (``algo.kind``), with or without a GA population, as a
    `ris_torchrl.method.LearningMethod`: one generation is every individual (or env) playing one
    episode, stored with the learning reward, then ``trainer.updates_per_generation`` gradient
    steps (Eqs. 34-37) once the buffer holds ``trainer.learning_starts`` transitions."""

    settings = OffPolicySettings

    @staticmethod
    def check_config(cfg: DictConfig) -> None:
        """The checks across settings: a GA population needs a P-DQN critic; eps_end <= eps_init;
        the initial charging time within the slot."""
        algo, t_d = cfg.algo, cfg.env.t_d
        if algo.population and algo.kind != "pdqn":
            raise ValueError(
                f"algo.population={algo.population!r} is invalid with algo.kind={algo.kind}: allowed 0 "
                "(the GA population needs a P-DQN critic to pick the devices)"
            )
        check("algo.eps_end", algo.eps_end, (lambda v: v <= algo.eps_init, f"[0, algo.eps_init={algo.eps_init!r}]"))
        if algo.initial_delta is not None:
            check("algo.initial_delta", algo.initial_delta, (lambda v: v <= t_d, f"null or [0, env.t_d={t_d}]"))

    @staticmethod
    def runs_on_any_device_count(algo: DictConfig) -> bool:
        """Never: the networks' input and output sizes are fixed by the device count."""
        return False

    policy_factory = staticmethod(policy_factory)

    def __init__(self, run: TrainingRun):
        self.algo, self.trainer = run.algo, run.trainer
        self.env, self.agent, self.collector, self.population = build_parts(run)
        self.n_envs = self.env.batch_size[0]
        self.frames_per_generation = self.n_envs * run.system.n_slots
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

    def progress(self, row: dict) -> dict[str, str]:
        return {
            "best": f"{row['best_fitness']:.0f}",
            "aoi": f"{row['train_aoi']:.1f}",
            "energy": f"{row['train_energy']:.0f}",
        }

    def train_generation(self, generation: int) -> tuple[dict, dict[str, float]]:
        learner, exploration = self.agent.learner, self.agent.exploration
        if self.batches is None:
            self.batches = iter(self.collector)
        # collect one generation: every individual (or env) plays one episode
        tic = time.perf_counter()
        batch = next(self.batches)
        learner.store(batch, reward=learning_reward(batch, self.algo))
        fitness = batch["next", "reward"].reshape(self.n_envs, -1).sum(-1)  # episode returns
        exploration.step(self.frames_per_generation)
        rollout_s = time.perf_counter() - tic

        # gradient updates of the RL actor and the critic (Eqs. 34-37)
        tic = time.perf_counter()
        ready = len(learner.buffer) >= self.trainer.learning_starts
        losses = learner.learn(self.trainer.updates_per_generation if ready else 0)
        update_s = time.perf_counter() - tic

        row = {
            "generation": generation,
            "frames": generation * self.frames_per_generation,
            "best_fitness": fitness.max().item(),
            "mean_fitness": fitness.mean().item(),
            "train_aoi": batch["next", "aoi_mean"].mean().item(),
            "train_energy": batch["next", "uav_energy"].mean().item(),
            "epsilon": exploration.eps.item(),
            "rollout_s": rollout_s,
            "update_s": update_s,
            "loss_value": losses.get("loss_value", float("nan")),
            "loss_actor": losses.get("loss_actor", float("nan")),
        }
        return row, losses

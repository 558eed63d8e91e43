"""The generational off-policy loop of the paper's learners (Algorithm 1): each generation the GA
population (or ``trainer.envs`` episodes of the exploring RL policy) plays one episode into the
replay buffer, then ``trainer.updates_per_generation`` updates of the critic and the RL actor."""

from __future__ import annotations

import copy
import time

import torch
from omegaconf import DictConfig
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector

from .. import checkpoint
from ..agents import Agent, build_agent, make_population
from ..collectors import EvolutionaryCollector, Population, actor_parameters
from ..envs import RISUAVEnv
from ..harness import TrainingRun
from ..replay import make_replay_buffer


def learning_reward(transitions, algo: DictConfig) -> torch.Tensor:
    """The reward the learner sees: the env's, plus (``algo.aoi_shaping``) the potential-based
    shaping gamma Phi(s') - Phi(s) with Phi = -mean AoI / (1 - gamma), times ``algo.reward_scale``.

    Potential-based shaping keeps the optimal policies of the discounted problem (Ng, Harada and
    Russell 1999). With the ``mean`` AoI reward it turns -A[t+1] into (A[t] - A[t+1]) / (1 - gamma),
    so the values lose the large state-dependent part -A / (1 - gamma) that hides the differences
    between devices. Fitness and evaluation use the env's reward.
    """
    reward = transitions["next", "reward"]
    if algo.aoi_shaping:
        before, after = transitions["aoi_mean"], transitions["next", "aoi_mean"]
        reward = reward + ((before - algo.gamma * after) / (1 - algo.gamma)).unsqueeze(-1)
    return reward * algo.reward_scale


def greedy_policy(agent: Agent, params: dict):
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
    return lambda params: greedy_policy(agent, params)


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


def train_offpolicy(run: TrainingRun) -> dict:
    """Train a P-DQN, P-DDPG or DQN learner (``algo.kind``), with or without a GA population."""
    algo, trainer = run.algo, run.trainer
    env, agent, collector, population = build_parts(run)
    learner, n_envs, frames_per_generation = agent.learner, env.batch_size[0], env.batch_size[0] * run.system.n_slots

    def current() -> dict:
        """The current policy: the generation's fittest actor (the RL actor without a population), the critic."""
        actor = population.best if population else actor_parameters(agent.actor.module)
        return {"actor": actor, "critic": actor_parameters(agent.critic.module)}

    def state() -> dict:
        collected = collector.state_dict() if population else {}
        return {
            "current": current(),
            "agent": agent.state_dict(),
            "collector": collected,
            "env_generator": env.generator.get_state(),
        }

    make_policy = lambda params: greedy_policy(agent, params)  # noqa: E731
    resumed = run.resume()
    if resumed is not None:
        with run.restoring():
            agent.load_state_dict(resumed["agent"])
            if population:
                collector.load_state_dict(resumed["collector"])
            env.generator.set_state(resumed["env_generator"])

    batches = iter(collector)
    for generation in run.generations(state):
        # collect one generation: every individual (or env) plays one episode
        tic = time.perf_counter()
        batch = next(batches)
        learner.store(batch, reward=learning_reward(batch, algo))
        fitness = batch["next", "reward"].reshape(n_envs, -1).sum(-1)  # episode returns
        agent.exploration.step(frames_per_generation)
        rollout_s = time.perf_counter() - tic

        # gradient updates of the RL actor and the critic (Eqs. 34-37)
        tic = time.perf_counter()
        losses = learner.learn(trainer.updates_per_generation if len(learner.buffer) >= trainer.learning_starts else 0)
        update_s = time.perf_counter() - tic
        run.check_finite(losses, learner.loss.parameters(), generation)

        row = {
            "generation": generation,
            "frames": generation * frames_per_generation,
            "best_fitness": fitness.max().item(),
            "mean_fitness": fitness.mean().item(),
            "train_aoi": batch["next", "aoi_mean"].mean().item(),
            "train_energy": batch["next", "uav_energy"].mean().item(),
            "epsilon": agent.exploration.eps.item(),
            "rollout_s": rollout_s,
            "update_s": update_s,
            "loss_value": losses.get("loss_value", float("nan")),
            "loss_actor": losses.get("loss_actor", float("nan")),
        }
        if run.evaluation_due(generation):
            run.evaluate_and_select(row, generation, make_policy, current())
        run.record(
            row, best=f"{row['best_fitness']:.0f}", aoi=f"{row['train_aoi']:.1f}", energy=f"{row['train_energy']:.0f}"
        )
    return run.finish_training(state(), make_policy)

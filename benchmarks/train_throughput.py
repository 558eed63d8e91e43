"""Seconds per AO-IPDQN generation (rollout vs gradient updates) and the speed-up of the vectorised
population rollout over rolling out the individuals one after another.

    python benchmarks/train_throughput.py [--generations 3] [--phase ao] [--device cuda]

Paper setting: psi = 10 actors plus the RL actor, T = 120 slots, networks [400, 200], batch 128,
the default trainer's updates per generation (conf/trainer/default.yaml). Figures go to benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import copy
import time

import torch
from omegaconf import OmegaConf
from tensordict.nn import TensorDictSequential

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.agents import build_agent, make_population
from ris_torchrl.collectors import EvolutionaryCollector, Population
from ris_torchrl.replay import make_replay_buffer

CONF = "ris_torchrl/conf"


def greedy_argmax(greedy: TensorDictSequential, collector: EvolutionaryCollector):
    """``td -> td``: the actor and critic, then the device of the largest value (one argument, as
    ``env.rollout`` wants a policy)."""

    def policy(td):
        greedy(td)
        td[collector.discrete_key] = td[collector.action_value_key].argmax(-1)
        return td

    return policy


def one_by_one(collector: EvolutionaryCollector, params, config: SystemConfig) -> float:
    """Seconds to roll out each stacked actor alone in its own single env, one after another."""
    start = time.perf_counter()
    for index in range(params.batch_size[0]):
        env = RISUAVEnv(config, batch_size=(1,), seed=index, device=collector.env.device)
        actor = copy.deepcopy(collector.actor)
        params[index].to_module(actor.module)
        greedy = TensorDictSequential(actor, collector.critic)

        with torch.no_grad():
            env.rollout(config.n_slots, greedy_argmax(greedy, collector))
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--phase", default="ao")
    parser.add_argument("--device", default="cpu")
    args = parser.parse_args()
    algo = OmegaConf.load(f"{CONF}/algo/ipdqn.yaml")
    trainer = OmegaConf.load(f"{CONF}/trainer/default.yaml")
    config = SystemConfig(phase=args.phase)
    torch.manual_seed(0)
    env = RISUAVEnv(config, batch_size=(algo.population + 1,), seed=0, device=args.device)
    buffer = make_replay_buffer(10**6, trainer.batch_size, prioritized=True, device=env.device)
    agent = build_agent(algo, env, buffer, anneal_frames=10**6, beta_steps=10**6)
    population = Population(make_population(algo, env), seed=0, device=env.device)
    collector = EvolutionaryCollector(
        env, agent.actor, agent.critic, population, exploration=agent.exploration, generations=args.generations
    )

    def now() -> float:  # seconds, after the GPU has finished what was queued
        if env.device.type == "cuda":
            torch.cuda.synchronize(env.device)
        return time.perf_counter()

    rollout_s, update_s = [], []
    batches = iter(collector)
    for _ in range(args.generations):
        tic = now()
        agent.learner.store(next(batches))
        rollout_s.append(now() - tic)
        tic = now()
        agent.learner.learn(trainer.updates_per_generation)
        update_s.append(now() - tic)
    rollout, updates = sum(rollout_s) / len(rollout_s), sum(update_s) / len(update_s)
    sequential = one_by_one(collector, population.evaluated, config)
    vectorised_tic = now()
    collector.rollout(population.evaluated)
    vectorised = now() - vectorised_tic
    card = torch.cuda.get_device_name(env.device) if env.device.type == "cuda" else "CPU"
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, phase {args.phase}, {card}\n")
    print("| quantity | seconds |")
    print("| --- | --- |")
    print(f"| rollout of psi + 1 = {algo.population + 1} episodes (one generation) | {rollout:.2f} |")
    print(f"| {trainer.updates_per_generation} gradient updates (batch {trainer.batch_size}, PER) | {updates:.2f} |")
    print(f"| generation total | {rollout + updates:.2f} |")
    print(
        f"| default run estimate ({trainer.generations} generations, without evaluations) | "
        f"{trainer.generations * (rollout + updates):.0f} |"
    )
    print(
        f"\npopulation rollout: vectorised {vectorised:.2f} s, one by one {sequential:.2f} s, "
        f"speed-up {sequential / vectorised:.1f}x"
    )


if __name__ == "__main__":
    main()

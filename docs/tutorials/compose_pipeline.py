"""AO-IPDQN from its parts in your own TorchRL loop: P-DQN modules, loss, prioritised replay and
the ``EvolutionaryCollector`` (a GA population of actors) on the RIS-UAV env.

``ris-train algo=ipdqn`` runs this pipeline (``ris_torchrl/loops/offpolicy.py``); writing the loop
yourself lets you change any part: another env with the same hybrid action layout, another
loss, another buffer, your own logging.

1. a batched env of batch size (psi + 1,): one row per individual plus one for the RL actor;
2. ``make_pdqn_modules`` for the RL actor, the shared critic and the greedy policy, and psi
   more actor networks for the population; ``HybridEGreedyModule`` explores;
3. ``PDQNLoss`` and ``make_replay_buffer(prioritized=True)`` in a ``Learner`` (two Adam
   optimisers, soft target updates, PER priorities, beta annealed to 1): the update step
   ``ris-train`` itself takes;
4. a ``Population`` of psi actors and the ``EvolutionaryCollector``, which yields one generation
   at a time, shape (psi + 1, T); its transitions go to the learner's buffer, then the learner
   takes gradient steps; at the start of the next generation the RL actor replaces the weakest
   individual and the GA breeds the rest;
5. the fittest actor (``population.best``) is evaluated greedily.

Run ``python docs/tutorials/compose_pipeline.py`` (about 15 s on a CPU) or add ``--quick``.
"""

from __future__ import annotations

import argparse
import copy

import torch
from tensordict.nn import TensorDictSequential

from ris_torchrl.collectors import EvolutionaryCollector, Population, elites, next_generation
from ris_torchrl.envs import RISUAVEnv, SystemConfig
from ris_torchrl.evaluation import evaluate
from ris_torchrl.learner import Learner
from ris_torchrl.modules import HybridEGreedyModule, make_pdqn_modules
from ris_torchrl.objectives import PDQNLoss
from ris_torchrl.replay import make_replay_buffer

# Rewards are of order -10 per slot; the learner sees them scaled (as ris-train's algo.reward_scale),
# the GA's fitness stays the unscaled episode return.
REWARD_SCALE = 0.01


def main(
    generations: int = 20,
    *,
    psi: int = 4,
    n_slots: int = 40,
    hidden: int = 128,
    updates_per_generation: int = 40,
    batch_size: int = 64,
    eval_episodes: int = 8,
    seed: int = 0,
) -> dict:
    """Trains AO-IPDQN for ``generations`` generations of ``psi`` individuals and returns
    the evaluation summary of the fittest actor, the fitness history and the collector."""
    torch.manual_seed(seed)

    # --- 1. the env: one row per individual, plus the RL actor -----------------------------------
    config = SystemConfig(n_slots=n_slots)
    env = RISUAVEnv(config, batch_size=(psi + 1,), seed=seed)
    frames_per_generation = (psi + 1) * n_slots

    # --- 2. networks and exploration ----------------------------------------------------------------
    sizes = dict(actor_hidden_sizes=[hidden, hidden], critic_hidden_sizes=[hidden, hidden])
    modules = make_pdqn_modules(env.observation_spec, env.action_spec, **sizes)
    # Only the individuals' nn.Modules: the collector copies and stacks their parameters. A larger
    # output-layer init than the RL actor's (1e-4) makes them behave differently from the start.
    individuals = [
        make_pdqn_modules(env.observation_spec, env.action_spec, actor_init_std=0.1, **sizes).actor.module
        for _ in range(psi)
    ]
    exploration = HybridEGreedyModule(
        env.action_spec,
        eps_init=1.0,
        eps_end=0.05,
        annealing_num_steps=max(1, generations * frames_per_generation // 2),
        param_noise_std=0.1,
    )

    # --- 3. the learner: loss, optimisers, prioritised replay -----------------------------------
    loss = PDQNLoss(modules.actor, modules.critic, inverting_gradients=True)
    loss.make_value_estimator(gamma=0.9)
    buffer = make_replay_buffer(
        generations * frames_per_generation,
        batch_size,
        prioritized=True,
        alpha=0.6,
        beta=0.4,
        generator=torch.Generator().manual_seed(seed),
    )
    learner = Learner.adam(
        loss,
        buffer,
        critic_lr=1e-3,
        actor_lr=1e-4,
        tau=0.01,
        grad_clip=10.0,
        beta_steps=generations * updates_per_generation,
    )

    # --- 4. the population, the evolutionary collector and the learning loop ---------------------
    population = Population(individuals, mutation_rate=0.9, seed=seed)
    collector = EvolutionaryCollector(
        env, modules.actor, modules.critic, population, generations=generations, exploration=exploration
    )
    history = []
    for generation, batch in enumerate(collector):  # batch: (psi + 1, n_slots)
        learner.store(batch, reward=batch["next", "reward"] * REWARD_SCALE)
        exploration.step(batch.numel())
        fitness = population.fitness  # episode return of each row; the last row is the RL actor
        learner.learn(updates_per_generation if len(buffer) >= batch_size else 0)
        history.append(
            {
                "generation": generation + 1,
                "best": fitness.max().item(),
                "mean": fitness[:-1].mean().item(),
                "rl_actor": fitness[-1].item(),
                "aoi": batch["next", "aoi_mean"].mean().item(),
            }
        )
        print(
            f"generation {generation + 1:3d}  fitness best {history[-1]['best']:8.1f}  "
            f"population mean {history[-1]['mean']:8.1f}  RL actor {history[-1]['rl_actor']:8.1f}  "
            f"AoI {history[-1]['aoi']:5.2f}  epsilon {exploration.eps.item():.2f}  "
            f"beta {float(buffer.sampler.beta):.2f}"
        )

    # The GA step the collector takes before each generation, by hand (a pure function of the
    # stacked parameters): the fittest half survives unchanged, the other half are children.
    fitness = population.fitness[:psi]
    n_elite = psi - psi // 2
    children = next_generation(population.params, fitness, torch.Generator().manual_seed(seed))
    elites_kept = bool((children[:n_elite] == population.params[elites(fitness, n_elite)]).all())
    print(f"GA step: {children.batch_size[0]} individuals, the {n_elite} elites kept unchanged: {elites_kept}")

    # --- 5. evaluate the fittest actor greedily (deterministic exploration mode) -----------------
    best_actor = copy.deepcopy(modules.actor)
    population.best.to_module(best_actor.module)
    greedy = TensorDictSequential(best_actor, modules.critic, modules.policy.module[-1])
    summary, _, _ = evaluate(lambda env: greedy, config, eval_episodes, seed=12345)
    print(
        f"fittest actor over {eval_episodes} episodes: AoI {summary['aoi']:.2f}, "
        f"energy per slot {summary['energy_per_slot']:.1f} J, return {summary['return']:.1f}"
    )
    collector.shutdown()
    return {"summary": summary, "history": history, "elites_kept": elites_kept}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=20)
    parser.add_argument("--psi", type=int, default=4, help="population size (the paper: 10)")
    parser.add_argument("--quick", action="store_true", help="a few seconds: 2 generations of a tiny problem")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)  # small networks: one CPU thread avoids oversubscription
    if args.quick:
        main(2, psi=2, n_slots=8, hidden=32, updates_per_generation=4, batch_size=8, eval_episodes=2, seed=args.seed)
    else:
        main(args.generations, psi=args.psi, seed=args.seed)

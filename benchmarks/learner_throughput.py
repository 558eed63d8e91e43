"""End-to-end training throughput: env steps consumed per second of training (collection and
learning, evaluations excluded) of each learner at its default settings, side by side in one run.

    python benchmarks/learner_throughput.py [--generations 3] [--algos ipdqn dqn hppo hppo_candidates generalist]

Each learner trains through ``ris_torchrl.train.train`` (the ``ris-train`` loop itself) for a few
generations of the default scenario and trainer; its rate is the frames of those generations over
their rollout and update seconds from ``metrics.csv``, the first generation left out (warm-up).
Beside it, the env's own rate in the same run: the learner's training env (its batch, its phase
controller) stepped with random actions and nothing else (the fastest of 5 episodes), and the
learner's share of it.
The collection and learning columns are seconds per generation (learning: GAE and the minibatch
steps, or the gradient updates). The ratio columns are against AO-IPDQN and against PPO over the
candidates with the MLP policy (``hppo_candidates``; the generalist's attention network is the
same method on per-device tokens).
Figures go to benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import csv
import tempfile
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_module

import ris_torchrl.train as ris_train
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.policies import RandomPolicy


def env_steps_per_second(cfg, episodes: int = 5) -> float:
    """Env steps per second of ``cfg``'s training env alone (batch ``trainer.envs``, the phase the
    method trains with), random actions: the fastest of ``episodes`` episodes after a warm-up slot."""
    system = SystemConfig.from_config(cfg.env)
    system = system.replace(phase=cfg.algo.get("train_phase") or system.phase)
    env = RISUAVEnv(system, batch_size=(cfg.trainer.envs,), seed=0)
    policy = RandomPolicy(env, seed=0)
    state = env.step_and_maybe_reset(policy(env.reset()))[1]
    seconds = []
    for _ in range(episodes):
        tic = time.perf_counter()
        for _ in range(system.n_slots):
            state = env.step_and_maybe_reset(policy(state))[1]
        seconds.append(time.perf_counter() - tic)
    return system.n_slots * cfg.trainer.envs / min(seconds)


def steps_per_second(algo: str, generations: int, directory: Path) -> tuple[float, int, float, float, float]:
    """Env steps per second of ``algo``'s training loop, the env steps of one generation, its
    mean seconds of collection and of learning per generation, and its env's own steps per second."""
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose(
            "config",
            overrides=[
                f"algo={algo}",
                f"trainer.generations={generations}",
                f"trainer.eval_every={generations}",
                "trainer.eval_episodes=1",
                "trainer.progress=false",
                "threads=1",
            ],
        )
    ris_train.train(cfg, directory / algo)
    rows = list(csv.DictReader((directory / algo / "metrics.csv").open()))[1:]
    frames = int(rows[0]["frames"]) // int(rows[0]["generation"])
    rollout, update = (sum(float(row[key]) for row in rows) / len(rows) for key in ("rollout_s", "update_s"))
    return frames / (rollout + update), frames, rollout, update, env_steps_per_second(cfg)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=3, help="generations per learner (the first is warm-up)")
    parser.add_argument("--algos", nargs="+", default=["ipdqn", "dqn", "hppo", "hppo_candidates", "generalist"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    rates = {}
    with tempfile.TemporaryDirectory() as directory:
        for algo in args.algos:
            rates[algo] = steps_per_second(algo, args.generations, Path(directory))
    print(f"torch {torch.__version__}, 1 thread, {args.generations - 1} timed generations per learner\n")
    base_name = "ipdqn" if "ipdqn" in rates else next(iter(rates))  # the ratios' base: AO-IPDQN, else the first
    print(
        "| learner | env steps per generation | collection s | learning s | env steps/s (learning included) "
        f"| ratio to {base_name} | to hppo_candidates | its env alone: steps/s | share of it |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    base = rates[base_name][0]
    mlp = rates.get("hppo_candidates", (float("nan"),))[0]
    for algo, (rate, frames, rollout, update, alone) in rates.items():
        ratios = f"{rate / base:.1f} | {rate / mlp:.2f} | {alone:,.0f} | {rate / alone:.1%}"
        print(f"| {algo} | {frames:,} | {rollout:.1f} | {update:.1f} | {rate:,.0f} | {ratios} |")


if __name__ == "__main__":
    main()

"""``device=cuda`` end to end: a population rollout, its storage and updates on the GPU, and a
whole ``ris-train`` run (skipped where CUDA is absent)."""

from __future__ import annotations

import math

import pytest
import torch
from hydra import compose, initialize_config_module

import ris_torchrl.train as ris_train
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.agents import build_agent, make_population
from ris_torchrl.collectors import EvolutionaryCollector, Population
from ris_torchrl.objectives import learning_reward
from ris_torchrl.replay import make_replay_buffer

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")


def config(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=["trainer=smoke", "trainer.progress=false", "device=cuda", *overrides])


def test_population_rollout_and_update_stay_on_the_gpu():
    algo = config().algo
    env = RISUAVEnv(SystemConfig(), batch_size=(algo.population + 1,), seed=0, device="cuda")
    buffer = make_replay_buffer(10_000, 32, prioritized=True, device=env.device)
    agent = build_agent(algo, env, buffer, anneal_frames=1000, beta_steps=10)
    population = Population(make_population(algo, env), seed=0, device=env.device)
    collector = EvolutionaryCollector(env, agent.actor, agent.critic, population, exploration=agent.exploration)
    batch = next(iter(collector))
    assert batch.device.type == "cuda" and batch["next", "reward"].is_cuda
    agent.learner.store(batch, reward=learning_reward(batch, algo))
    losses = agent.learner.learn(2)
    assert all(math.isfinite(value) for value in losses.values())
    assert all(p.is_cuda for p in agent.learner.loss.parameters())


@pytest.mark.parametrize("algo", ["ipdqn", "dqn", "greedy"])
def test_ris_train_runs_on_the_gpu(tmp_path, algo):
    summary = ris_train.train(config(f"algo={algo}"), tmp_path)
    assert math.isfinite(summary["aoi"]) and summary["aoi"] >= 1.0

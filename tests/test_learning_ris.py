"""Learning regression on the RIS-UAV system: AO-IPDQN trained by ``ris-train``'s own loop on a
reduced scenario must beat Random by a wide margin (this test fails if learning breaks again)."""

from __future__ import annotations

import pytest
from hydra import compose, initialize_config_module

import ris_torchrl.train as ris_train
from ris_torchrl.objectives import learning_reward

# 4 devices in 160 m x 160 m, 48 slots, exact phases (fast); a small network and population
SCENARIO = [
    "env.n_devices=4",
    "env.x_max=160",
    "env.y_max=160",
    "env.ris_positions=[[80,80,20]]",
    "env.n_slots=48",
    "env.phase=optimal",
]
TRAINER = [
    "trainer.generations=16",
    "trainer.updates_per_generation=60",
    "trainer.batch_size=64",
    "trainer.learning_starts=256",
    "trainer.eval_every=4",
    "trainer.eval_episodes=16",
    "trainer.checkpoint_every=100",
    "trainer.progress=false",
    "algo.hidden_sizes=[64,64]",
]
POPULATION = {"ipdqn": ["algo.population=4"], "dqn": []}


def run(tmp_path, algo: str, *overrides: str) -> dict:
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=[f"algo={algo}", *SCENARIO, *overrides])
    return ris_train.train(cfg, tmp_path / algo)


@pytest.mark.e2e  # trains each learner to its target (about 10 s each)
@pytest.mark.parametrize("algo", ["ipdqn", "dqn"])
def test_learner_beats_random_by_a_wide_margin(tmp_path, algo):
    random = run(tmp_path, "random", "trainer.eval_episodes=16")
    learned = run(tmp_path, algo, *TRAINER, *POPULATION[algo])
    assert learned["aoi"] < 0.6 * random["aoi"], (learned["aoi"], random["aoi"])


def test_shaped_reward_is_the_aoi_decrease_over_one_minus_gamma():
    import torch
    from omegaconf import OmegaConf
    from tensordict import TensorDict

    # mean AoI 10 -> 11 (no upload) and 10 -> 7 (an upload), env rewards -11 - 5 and -7 - 5 (energy 5)
    transitions = TensorDict(
        {
            "aoi_mean": torch.tensor([10.0, 10.0]),
            "next": {"aoi_mean": torch.tensor([11.0, 7.0]), "reward": torch.tensor([[-16.0], [-12.0]])},
        },
        batch_size=[2],
    )
    algo = OmegaConf.create({"aoi_shaping": True, "gamma": 0.9, "reward_scale": 0.5})
    shaped = learning_reward(transitions, algo)
    # (A[t] - A[t+1]) / (1 - gamma) - 5, times the scale
    torch.testing.assert_close(shaped, 0.5 * torch.tensor([[-10.0 - 5.0], [30.0 - 5.0]]))
    plain = learning_reward(transitions, OmegaConf.merge(algo, {"aoi_shaping": False}))
    torch.testing.assert_close(plain, 0.5 * torch.tensor([[-16.0], [-12.0]]))

"""The gymnasium adapter of the RIS-UAV model."""

import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env

import ris_torchrl  # noqa: F401  (registers RISUAV-v0)
from ris_torchrl import SystemConfig


def test_make_and_check_env():
    env = gymnasium.make("ris_torchrl:RISUAV-v0")
    check_env(env.unwrapped, skip_render_check=True)
    assert isinstance(env.action_space, gymnasium.spaces.Tuple)
    assert env.action_space[0].n == 10 and len(env.action_space[1]) == 10
    assert env.action_space[1][0].shape == (3,)


def test_episode_truncates_and_reports_metrics():
    env = gymnasium.make("ris_torchrl:RISUAV-v0", config=SystemConfig(n_slots=6, n_devices=3))
    obs, info = env.reset(seed=3)
    assert obs.shape == (2 + 4 * 3,) and obs.dtype == np.float32
    steps, truncated = 0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated and np.isfinite(reward)
        steps += 1
    assert steps == 6 and info["aoi"].shape == (3,)


def test_seeded_resets_repeat():
    env = gymnasium.make("ris_torchrl:RISUAV-v0", n_slots=4)
    action = (1, tuple(np.array([5.0, 5.0, 0.5], dtype=np.float32) for _ in range(10)))
    runs = []
    for _ in range(2):
        env.reset(seed=11)
        runs.append([env.step(action)[4]["energy"] for _ in range(4)])
    assert all(np.array_equal(a, b) for a, b in zip(*runs))

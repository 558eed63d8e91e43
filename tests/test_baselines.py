"""The baselines' defining behaviour: Fixed's diagonal at the maximum-endurance speed and its
round-robin schedule, Greedy's "oldest device that can upload" with delta = t_d - tau, Random's
uniform draws."""

import math

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs.energy import max_endurance_speed
from ris_torchrl.policies import FixedPolicy, GreedyPolicy, RandomPolicy
from ris_torchrl.policies.heuristics import can_upload, upload_time


def blocks(rollout, n):
    """The scheduled device's (a_x, a_y, delta) of every step, and the device."""
    k = rollout["action", "discrete"].long()
    params = rollout["action", "params"].unflatten(-1, (n, 3))
    return params.gather(-2, k[..., None, None].expand(*k.shape, 1, 3))[..., 0, :], k


@pytest.mark.parametrize("t_d", [1.0, 0.8])
def test_fixed_flies_the_diagonal_at_the_maximum_endurance_speed_round_robin(t_d):
    """Along the diagonal and back at the maximum-endurance speed (10.2 m/s, Zeng et al. 2019):
    out for the first 565 m, back toward the start, out again; round robin; a fixed charge."""
    config = SystemConfig(move_frame="absolute", n_slots=120, t_d=t_d)
    env = RISUAVEnv(config, batch_size=(2,), seed=0)
    rollout = env.rollout(120, FixedPolicy(env, charge_time=0.3))
    block, k = blocks(rollout, config.n_devices)
    assert torch.equal(k, (torch.arange(120) % config.n_devices).expand(2, 120))
    assert torch.allclose(block[..., 2], torch.full((2, 120), 0.3))
    speed = max_endurance_speed(config)
    assert 10.0 < speed < 10.5
    length = math.hypot(config.x_max, config.y_max)
    along = []
    for slot in range(1, 121):
        travelled = speed * t_d * slot
        along.append(
            travelled
            if travelled <= length
            else 2 * length - travelled
            if travelled <= 2 * length
            else travelled - 2 * length
        )
    diagonal = torch.tensor(along)[:, None] * torch.tensor([config.x_max, config.y_max]) / length
    assert torch.allclose(rollout["next", "uav_position"], diagonal.expand(2, 120, 2).float(), atol=1e-3)


def test_greedy_schedules_the_oldest_device_that_can_upload_and_charges_the_rest_of_the_slot():
    config = SystemConfig(n_slots=60)
    env = RISUAVEnv(config, batch_size=(4,), seed=3)
    rollout = env.rollout(60, GreedyPolicy(env))
    block, k = blocks(rollout, config.n_devices)
    position, aoi, energy = rollout["next", "uav_position"], rollout["aoi"], rollout["energy"]
    tau = upload_time(config, env.device_positions[:, None], env.ris_positions, position[..., None, :], 2.0)[..., 0, :]
    ready = can_upload(config, tau, energy)
    some = ready.any(-1)
    assert some.float().mean() > 0.5  # Greedy is usually where someone can upload
    oldest_ready = torch.where(ready, aoi, torch.full_like(aoi, -1.0)).amax(-1)
    assert torch.equal(aoi.gather(-1, k[..., None])[..., 0][some], oldest_ready[some])
    tau_k = tau.gather(-1, k[..., None])[..., 0]
    assert torch.allclose(block[..., 2][some], config.t_d - tau_k[some], atol=1e-5)
    assert torch.equal(block[..., 2][~some], torch.full_like(block[..., 2][~some], config.t_d))


def test_random_draws_devices_moves_and_charging_times_uniformly():
    config = SystemConfig(move_frame="absolute", n_slots=50)
    env = RISUAVEnv(config, batch_size=(64,), seed=0)
    rollout = env.rollout(50, RandomPolicy(env, seed=1))
    block, k = blocks(rollout, config.n_devices)
    counts = torch.bincount(k.flatten(), minlength=config.n_devices).float()
    expected = k.numel() / config.n_devices  # 320 per device
    assert ((counts - expected).abs() < 4 * math.sqrt(expected)).all()
    for values, low, high in ((block[..., 0], -20.0, 20.0), (block[..., 1], -20.0, 20.0), (block[..., 2], 0.0, 1.0)):
        assert low <= values.min() and values.max() <= high
        assert abs(values.mean().item() - (low + high) / 2) < 0.05 * (high - low)
        assert abs(values.std().item() - (high - low) / math.sqrt(12)) < 0.05 * (high - low)


def test_random_charges_for_a_uniform_part_of_the_slot():
    """delta uniform on [0, t_d]: with t_d = 0.5 s, 1000 draws within [0, 0.5] and past 0.45 s."""
    from tensordict import TensorDict

    env = RISUAVEnv(SystemConfig(t_d=0.5), batch_size=(1000,), seed=0)
    action = RandomPolicy(env, seed=1)(TensorDict({"uav_position": torch.zeros(1000, 2)}, [1000]))
    delta = blocks(action, env.config.n_devices)[0][:, 2]
    assert 0.0 <= delta.min() and 0.45 < delta.max() <= 0.5

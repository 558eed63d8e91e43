"""The scheduled device's effective gain in the env against an independent computation: the
channels of Eqs. (1), (2), (4) built here with the env's draws, the discrete phases by brute force."""

import itertools
import math

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs import channels

BATCH = 6


def scheduled_gain(env: RISUAVEnv, position: torch.Tensor, scheduled: torch.Tensor, seed: int) -> torch.Tensor:
    env.generator.manual_seed(seed)
    return env._gains(position, scheduled).gather(-1, scheduled[:, None]).squeeze(-1)


def independent_best_gain(env: RISUAVEnv, position: torch.Tensor, scheduled: torch.Tensor, seed: int, ris=None):
    """max over every phase vector of |h_UD + sum_m h_RD[m] h_UR[m] phi_m|^2 for the scheduled
    device, with the direct and scattered draws the env makes first (same generator, same order),
    over the RIS ``ris`` (BATCH, 3) of each env (default: the config's first)."""
    cfg = env.config
    generator = torch.Generator().manual_seed(seed)
    direct_noise = channels.complex_normal((BATCH, cfg.n_devices), generator, "cpu")
    scattered = channels.complex_normal((BATCH, cfg.n_elements), generator, "cpu")
    uav = channels.with_height(position, cfg.h_u)
    device = channels.with_height(env.device_positions[torch.arange(BATCH), scheduled], 0.0)
    ris = torch.tensor(cfg.ris_positions[0]).expand(BATCH, 3) if ris is None else ris
    h_ud = channels.direct_channel(
        channels.distance(uav, device), direct_noise.gather(-1, scheduled[:, None])[:, 0], cfg
    )
    los, scale = channels.ris_device_components(ris, device[:, None, :], cfg)
    h_rd = los[:, 0] + scale[:, 0, None] * scattered
    cascade = h_rd * channels.uav_ris_channel(uav, ris, cfg)
    levels = [
        channels.phase_shifts(torch.tensor(list(p)), cfg.bits)
        for p in itertools.product(range(2**cfg.bits), repeat=cfg.n_elements)
    ]
    gains = torch.stack([(h_ud + (cascade * phi).sum(-1)).abs().square() for phi in levels], -1)
    return gains.max(-1).values


def env_and_state(phase: str, resample_layout: bool = False):
    config = SystemConfig(m_r=2, m_c=3, bits=1, phase=phase, resample_layout=resample_layout)
    env = RISUAVEnv(config, batch_size=(BATCH,), seed=0)
    env.reset()  # with resample_layout, a layout of its own in every env
    position = torch.tensor([[200.0, 200.0], [180.0, 230.0], [100.0, 50.0], [250.0, 150.0], [0.0, 0.0], [210.0, 190.0]])
    return env, position, torch.tensor([0, 3, 5, 7, 9, 2])


@pytest.mark.parametrize("resample_layout", [False, True], ids=["fixed layout", "resampled layouts"])
def test_the_optimal_controller_reaches_the_brute_force_gain_of_the_scheduled_device(resample_layout):
    env, position, scheduled = env_and_state("optimal", resample_layout)
    if resample_layout:
        assert not torch.equal(env.device_positions[0], env.device_positions[1])
    best = independent_best_gain(env, position, scheduled, seed=11)
    assert torch.allclose(scheduled_gain(env, position, scheduled, seed=11), best, rtol=1e-4, atol=0.0)


def test_the_controllers_order_on_the_scheduled_device():
    """Mean gain over many states: optimal above ao, ao at least fixed and off (the RIS's share
    of the scheduled device's gain is what the controller changes)."""
    means = {}
    for phase in ("optimal", "ao", "fixed", "off"):
        config = SystemConfig(bits=2, phase=phase)
        env = RISUAVEnv(config, batch_size=(512,), seed=0)
        position = torch.tensor(config.ris_positions[0][:2]).expand(512, 2)  # above the RIS: its share is large
        scheduled = torch.arange(512) % config.n_devices
        env.generator.manual_seed(5)
        means[phase] = env._gains(position, scheduled).gather(-1, scheduled[:, None]).mean().item()
    assert means["optimal"] > means["ao"] >= max(means["fixed"], means["off"])
    assert means["optimal"] > 2 * means["off"]


def test_resampled_layouts_in_a_two_dimensional_batch():
    """A (2, 3) batch of envs, each with its own layout: the same brute-force gains as the six
    states flattened (the resampled path indexes the serving RIS and links per env)."""
    config = SystemConfig(m_r=2, m_c=3, bits=1, phase="optimal", resample_layout=True)
    env = RISUAVEnv(config, batch_size=(2, 3), seed=0)
    env.reset()
    flat = RISUAVEnv(config, batch_size=(BATCH,), seed=0)
    flat.device_positions = env.device_positions.reshape(BATCH, config.n_devices, 2).clone()
    _, position, scheduled = env_and_state("optimal")
    best = independent_best_gain(flat, position, scheduled, seed=11)
    env.generator.manual_seed(11)
    gains = env._gains(position.reshape(2, 3, 2), scheduled.reshape(2, 3))
    got = gains.gather(-1, scheduled.reshape(2, 3, 1)).reshape(BATCH)
    assert torch.allclose(got, best, rtol=1e-4, atol=0.0)


def test_drawn_ris_positions_give_the_brute_force_gain_over_each_envs_serving_ris():
    """``resample_ris``: every env draws its own two RISs; the scheduled device is served by the
    nearer of its env's two (Remark 1, found here by a plain loop) and reaches the brute-force
    gain over that RIS."""
    surfaces = [[200.0, 200.0, 20.0], [100.0, 300.0, 10.0]]
    config = SystemConfig(m_r=2, m_c=3, bits=1, phase="optimal", resample_ris=True, ris_positions=surfaces)
    env = RISUAVEnv(config, batch_size=(BATCH,), seed=0)
    env.reset()
    _, position, scheduled = env_and_state("optimal")
    nearest = []
    for b in range(BATCH):
        device = [*env.device_positions[b, scheduled[b]].tolist(), 0.0]
        distances = [math.dist(device, ris) for ris in env.ris_positions[b].tolist()]
        nearest.append(distances.index(min(distances)))
    assert set(nearest) == {0, 1}  # both RISs serve somewhere
    serving = env.ris_positions[torch.arange(BATCH), torch.tensor(nearest)]
    best = independent_best_gain(env, position, scheduled, seed=11, ris=serving)
    assert torch.allclose(scheduled_gain(env, position, scheduled, seed=11), best, rtol=1e-4, atol=0.0)

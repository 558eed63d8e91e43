"""Propulsion (Eq. 13) against the known figures of Zeng et al. (2019), and the harvest models."""

import math

import pytest
import torch

from ris_torchrl import SystemConfig
from ris_torchrl.envs.energy import harvested_power, max_endurance_speed, propulsion_power

CFG = SystemConfig()


def test_hover_power_is_blade_plus_induced():
    assert float(propulsion_power(0.0, CFG)) == pytest.approx(79.85 + 88.63, abs=1e-3)  # 168.48 W


@pytest.mark.parametrize("speed, watts", [(20.0, 178.3), (math.hypot(20, 20), 314.9), (10.21, 126.0)])
def test_power_at_known_speeds(speed, watts):
    assert float(propulsion_power(speed, CFG)) == pytest.approx(watts, abs=0.1)


def test_power_by_hand_at_ten_metres_per_second():
    v = 10.0
    blade = 79.85 * (1 + 3 * v**2 / 120**2)
    induced = 88.63 * math.sqrt(math.sqrt(1 + (v / 4.03) ** 4 / 4) - (v / 4.03) ** 2 / 2)
    parasite = 0.5 * 0.6 * 1.225 * 0.05 * 0.503 * v**3
    assert float(propulsion_power(v, CFG)) == pytest.approx(blade + induced + parasite, rel=1e-6)


def test_maximum_endurance_speed_and_power():
    v = max_endurance_speed(CFG)
    assert v == pytest.approx(10.21, abs=0.01)
    assert float(propulsion_power(v, CFG)) == pytest.approx(126.0, abs=0.05)


def test_maximum_range_speed():
    speeds = torch.linspace(1.0, 28.0, 27001, dtype=torch.float64)
    energy_per_metre = propulsion_power(speeds, CFG) / speeds
    best = speeds[energy_per_metre.argmin()].item()
    assert best == pytest.approx(18.30, abs=0.02)
    assert energy_per_metre.min().item() == pytest.approx(8.83, abs=0.01)


def test_power_is_batched():
    speeds = torch.tensor([[0.0, 10.0], [20.0, 28.28]])
    assert propulsion_power(speeds, CFG).shape == (2, 2)


def test_linear_harvest_is_eta_times_input():
    p_in = torch.tensor([0.0, 1e-7, 3e-6])
    assert torch.allclose(harvested_power(p_in, CFG), 0.7 * p_in)


def test_logistic_harvest_starts_at_zero_rises_and_saturates():
    cfg = SystemConfig(harvest="logistic")
    p_in = torch.logspace(-9, -3, 50)
    out = harvested_power(torch.cat([torch.zeros(1), p_in]), cfg)
    assert out[0].abs().item() < 1e-12
    assert torch.all(out[1:].diff() >= 0)
    assert out[-1].item() == pytest.approx(cfg.harvest_saturation, rel=1e-3)
    assert torch.all(out <= cfg.harvest_saturation * (1 + 1e-6))

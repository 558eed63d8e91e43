"""UAV propulsion power (Eq. 13) and the IoTD harvest models (Eq. 8, Remark 3)."""

from __future__ import annotations

import math

import torch

from .config import SystemConfig


def propulsion_power(speed: torch.Tensor | float, config: SystemConfig) -> torch.Tensor:
    """Rotary-wing propulsion power in W at horizontal speed ``speed`` (m/s), Eq. (13).

    Blade profile, induced and parasite terms of Zeng et al. (2019); the energy of a slot
    is this power times t_d.
    """
    v = torch.as_tensor(speed, dtype=torch.get_default_dtype())
    ratio = (v / config.v_h) ** 2
    blade = config.p_s * (1.0 + 3.0 * v**2 / config.u_r**2)
    induced = config.p_m * torch.sqrt(torch.sqrt(1.0 + ratio**2 / 4.0) - ratio / 2.0)
    parasite = 0.5 * config.d0 * config.rho * config.z * config.g * v**3
    return blade + induced + parasite


def max_endurance_speed(config: SystemConfig, v_max: float | None = None) -> float:
    """Speed (m/s) minimising the propulsion power, found by golden-section search.

    The power curve is unimodal on [0, v_max]; ``v_max`` defaults to the largest speed a
    slot allows, sqrt(2) a_max / t_d.
    """
    low, high = 0.0, v_max if v_max is not None else math.sqrt(2.0) * config.a_max / config.t_d
    inv_phi = (math.sqrt(5.0) - 1.0) / 2.0
    power = lambda v: float(propulsion_power(v, config))  # noqa: E731
    for _ in range(100):
        a = high - inv_phi * (high - low)
        b = low + inv_phi * (high - low)
        if power(a) < power(b):
            high = b
        else:
            low = a
    return 0.5 * (low + high)


def harvested_power(received_power: torch.Tensor, config: SystemConfig) -> torch.Tensor:
    """DC power (W) harvested from RF power ``received_power`` = P_U G_n (W).

    ``linear``: eta * P_in, Eq. (8). ``logistic``: the saturating model of Boshkovska et al.
    (2015), M (sigmoid(a (P_in - b)) - Omega) / (1 - Omega) with Omega = sigmoid(-a b), which is
    0 at P_in = 0 and tends to M (``harvest_saturation``) for strong inputs.
    """
    if config.harvest == "linear":
        return config.eta * received_power
    a, b, m = config.harvest_steepness, config.harvest_midpoint, config.harvest_saturation
    omega = torch.sigmoid(torch.tensor(-a * b, dtype=received_power.dtype))
    return m * (torch.sigmoid(a * (received_power - b)) - omega) / (1.0 - omega)

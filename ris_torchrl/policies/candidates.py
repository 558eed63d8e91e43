"""Action sets built from Greedy's rules, for the learners and the planner: Greedy's K = N + 2
candidate actions of a state (`GreedyCandidates`: what the rollout planner and PPO over the
candidates choose among) and every device's parameter block by rule (`TowardDeviceRule`: the
actor of ``algo=dqn``)."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torch import nn

from ..envs.ris_uav import PARAMS_PER_DEVICE, RISUAVEnv
from .heuristics import GreedyPolicy, action_params, can_upload, charging_time, upload_time_from_own_point


class GreedyCandidates(nn.Module):
    """The K = N + 2 candidate actions of each state, from Greedy's rules: 0 Greedy's own action;
    1 + n: fly as Greedy would with device n as its target, schedule n, charge the slot minus
    n's upload time from the new position (the whole slot if n cannot upload there); N + 1:
    Greedy's move and device with a whole-slot charge. The rollout planner chooses among them,
    and so does ``algo=hppo`` with ``algo.action=candidates``.

    ``forward(tensordict) -> (discrete (..., K), params (..., K, 3 N))`` reads
    ``uav_position``, ``aoi`` and ``energy``.
    """

    def __init__(self, env: RISUAVEnv, margin: float = 2.0):
        super().__init__()
        self.greedy = GreedyPolicy(env, margin=margin)
        self.env, self.config = env, env.config

    @property
    def size(self) -> int:
        """K, the number of candidates."""
        return self.config.n_devices + 2

    def forward(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor]:
        cfg, greedy = self.config, self.greedy
        position, energy = tensordict["uav_position"], tensordict["energy"]
        waypoints = greedy.waypoints(position, energy)  # once, for Greedy's action and the others
        greedy_device, greedy_move, greedy_delta = greedy.decide(position, tensordict["aoi"], energy, waypoints)
        greedy_params = action_params(self.env, greedy_device, position, greedy_move, greedy_delta)
        moves = (waypoints - position[..., None, :]).clamp(-cfg.a_max, cfg.a_max)
        tau = greedy.own_upload_time(position[..., None, :] + moves)  # (..., N)
        delta = charging_time(cfg, tau, greedy.can_upload(tau, energy))
        devices = torch.arange(cfg.n_devices, device=position.device).expand_as(tau)
        per_device = action_params(self.env, devices, position[..., None, :], moves, delta)
        charge_only = greedy_params.unflatten(-1, (cfg.n_devices, PARAMS_PER_DEVICE)).clone()
        charge_only[..., 2].scatter_(-1, greedy_device[..., None], cfg.t_d)  # Greedy's block charges all slot
        discrete = torch.cat([greedy_device[..., None], devices, greedy_device[..., None]], -1)
        params = torch.cat([greedy_params[..., None, :], per_device, charge_only.flatten(-2)[..., None, :]], -2)
        return discrete, params


class TowardDeviceRule(nn.Module):
    """Every device's parameter block by rule (the actor of ``algo=dqn``): block k flies toward
    device k (a_max per axis) and charges for the slot minus the upload time that `GreedyPolicy`
    estimates for device k from the new position (the whole slot if k cannot upload there).

    ``forward(uav_position (..., 2), energy (..., N)) -> params (..., 3 N)`` in the env's move
    frame, for any batch of envs with ``env``'s (fixed) device layout.
    """

    def __init__(self, env: RISUAVEnv, margin: float = 2.0):
        super().__init__()
        if not env.shares_layout:
            raise ValueError("TowardDeviceRule needs a fixed layout: allowed resample_layout=False, resample_ris=False")
        self.config, self.margin = env.config, margin
        self.register_buffer("devices", env.device_positions.reshape(-1, env.config.n_devices, 2)[0].clone())
        self.register_buffer("ris", env.ris_positions.clone())

    def forward(self, position: torch.Tensor, energy: torch.Tensor) -> torch.Tensor:
        """The K blocks (a_x, a_y, delta) for a UAV at ``position`` with device buffers ``energy``."""
        cfg = self.config
        toward = (self.devices - position[..., None, :]).clamp(-cfg.a_max, cfg.a_max)  # (..., K, 2)
        points = position[..., None, :] + toward  # device k's, after flying toward k
        tau = upload_time_from_own_point(cfg, self.devices, self.ris, points, self.margin)
        delta = charging_time(cfg, tau, can_upload(cfg, tau, energy))
        block_move = toward if cfg.move_frame == "absolute" else torch.zeros_like(toward)
        return torch.cat([block_move, delta[..., None]], -1).flatten(-2)

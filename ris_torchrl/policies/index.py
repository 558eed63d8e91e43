"""Index policies of AoI scheduling under Greedy's move and charge rules: Max-Weight and Whittle's
index (Kadota et al., "Scheduling Policies for Minimizing Age of Information in Broadcast Wireless
Networks", IEEE/ACM Trans. Networking 26(6), 2018), for a UAV that must fly to be heard.

Both score device n by its AoI h_n and the reliability p_n of serving it. In the broadcast
network p_n is the channel's success probability; here the link is good once the UAV stands where
n can upload, so p_n = 1 / s_n, with s_n the slots the UAV needs to get there (the slot's own move
counted: s_n = 1 when n can upload after this slot's move): one upload per s_n slots, the rate of a
channel of success probability 1 / s_n. The target is the ready device of the highest index
(Greedy's is the highest AoI), the rest is Greedy's (`GreedyPolicy`). No constant to tune.
docs/agents.md ("AoI index policies") derives the Whittle index used.
"""

from __future__ import annotations

import math

import torch

from .heuristics import GreedyPolicy, own_upload_time


class IndexPolicy(GreedyPolicy):
    """Greedy with the target chosen by an index of (h_n, p_n = 1 / s_n) (`index`)."""

    @staticmethod
    def index(aoi: torch.Tensor, reliability: torch.Tensor) -> torch.Tensor:
        """The priority (..., N) of ages ``aoi`` served with probability ``reliability`` per slot."""
        raise NotImplementedError

    def service_slots(self, position: torch.Tensor, waypoints: torch.Tensor) -> torch.Tensor:
        """s_n (..., N) >= 1: the first k such that device n can upload in time (mean channel,
        Greedy's margin) after k moves toward its waypoint from ``position`` (..., 2), a_max per
        axis each; one more than the moves that cross the area where no point on the way serves n."""
        cfg, env = self.config, self.env
        reach = math.ceil(max(cfg.x_max, cfg.y_max) / cfg.a_max)
        steps = torch.arange(1, reach + 1, device=position.device, dtype=position.dtype)[:, None]  # (K, 1)
        limit = steps * cfg.a_max  # k moves go at most k a_max along each axis
        offset = (waypoints - position[..., None, :])[..., None, :]  # (..., N, 1, 2)
        path = position[..., None, None, :] + offset.clamp(-limit, limit)  # (..., N, K, 2)
        own = own_upload_time(cfg, env.device_positions, env.ris_positions, path, self.margin)  # (..., N, K)
        return torch.where(own <= cfg.t_d, steps.T, torch.full_like(own, reach + 1.0)).amin(-1)

    def target_priority(self, position, aoi, waypoints) -> torch.Tensor:
        return self.index(aoi, 1.0 / self.service_slots(position, waypoints))


class MaxWeightPolicy(IndexPolicy):
    """Max-Weight: the largest drop of the Lyapunov function sum_n h_n^2 in one slot,
    p_n h_n (h_n + 2) (Kadota et al. 2018, section V), with p_n = 1 / s_n."""

    @staticmethod
    def index(aoi: torch.Tensor, reliability: torch.Tensor) -> torch.Tensor:
        return reliability * aoi * (aoi + 2.0)


class WhittlePolicy(IndexPolicy):
    """Whittle's index of one device served with probability p per slot: the charge per
    transmission at which sending at age h and waiting one slot more cost the same on average,
    W(h) = h (p h + 2 - p) / 2 (derived in docs/agents.md), with p_n = 1 / s_n."""

    @staticmethod
    def index(aoi: torch.Tensor, reliability: torch.Tensor) -> torch.Tensor:
        return aoi * (reliability * aoi + 2.0 - reliability) / 2.0

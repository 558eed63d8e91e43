"""Rule-based policies of the RIS-UAV system as batched TensorDict modules: the paper's Random and
Fixed, and Greedy, with the mean-channel estimates they share (upload time, whether a device can
upload, Greedy's charging time). The action sets built from Greedy's rules are in
`ris_torchrl.policies.candidates`.

The policies read the raw state keys of `RISUAVEnv` and write the full hybrid
action ``("action", "discrete")`` and ``("action", "params")``. The parameters of the
scheduled device's block are set; the other blocks are zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from ..envs.channels import distance, mean_rate, serving_ris, with_height
from ..envs.energy import max_endurance_speed
from ..envs.ris_uav import PARAMS_PER_DEVICE, RISUAVEnv
from ..rules import BOOLEAN, check, one_of, rules_of, setting
from ..schemas import MethodSettings

ACTION_KEYS = [("action", "discrete"), ("action", "params")]
GREEDY_SCHEDULES = ("ready", "target")


def upload_time(
    cfg, device_positions: torch.Tensor, ris_positions: torch.Tensor, position: torch.Tensor, margin: float
) -> torch.Tensor:
    """tau_n (..., P, N), s, each device at ``device_positions`` (..., N, 2) needs to upload
    ``margin`` Z_min bits to a UAV at each of the points ``position`` (..., P, 2), from the mean
    channel (`mean_rate`)."""
    return margin * cfg.z_min / mean_rate(cfg, device_positions, ris_positions, position)


def own_upload_time(
    cfg, device_positions: torch.Tensor, ris_positions: torch.Tensor, points: torch.Tensor, margin: float
) -> torch.Tensor:
    """tau_n (..., N, P), s, of each device n from each of its own points ``points`` (..., N, P, 2)
    only (`upload_time` with the device axis a batch axis: N times fewer channels than the whole
    (P, N) table of every device at every point). ``ris_positions``: (R, 3), or (..., R, 3) per system."""
    ris = ris_positions if ris_positions.dim() == 2 else ris_positions[..., None, :, :]
    return upload_time(cfg, device_positions[..., None, :], ris, points, margin)[..., 0]


def upload_time_from_own_point(
    cfg, device_positions: torch.Tensor, ris_positions: torch.Tensor, points: torch.Tensor, margin: float
) -> torch.Tensor:
    """tau_n (..., N), s, of each device n from its own point ``points[..., n, :]`` (`own_upload_time`
    with one point each)."""
    return own_upload_time(cfg, device_positions, ris_positions, points[..., None, :], margin)[..., 0]


def can_upload(cfg, upload_time: torch.Tensor, energy: torch.Tensor) -> torch.Tensor:
    """Whether each device can upload within the slot with the energy in its buffer."""
    return (upload_time <= cfg.t_d) & (energy >= upload_time * cfg.p_d)


def charging_time(cfg, upload_time: torch.Tensor, uploads: torch.Tensor) -> torch.Tensor:
    """Greedy's charging rule: the slot minus the upload time where the device uploads, else the whole slot."""
    return torch.where(uploads, cfg.t_d - upload_time, torch.full_like(upload_time, cfg.t_d))


class RulePolicy(TensorDictModuleBase):
    """The base of the policies that do not learn (the heuristics, the planner, the symmetric
    views): built by ``from_config`` from a method's ``algo.*``, each writes a scheduled device,
    its move (m) and charging time (s)."""

    out_keys = ACTION_KEYS

    def __init__(self, env: RISUAVEnv):
        super().__init__()
        self.config = env.config
        self.env = env

    @classmethod
    def from_config(cls, algo, seed: int):
        """``env -> policy``, with the options the method's config ``algo`` (``conf/algo/<name>.yaml``)
        and the run's ``seed`` give it (`options`)."""
        options = cls.options(algo, seed)
        return lambda env: cls(env, **options)

    @staticmethod
    def options(algo, seed: int) -> dict:
        """The constructor's keyword arguments from a method's config: none by default."""
        return {}

    settings: type[MethodSettings] = MethodSettings  # its algo.* keys, types and ranges, checked before a run

    def _write(self, tensordict: TensorDictBase, scheduled, move, delta) -> TensorDictBase:
        """Write the action that flies ``move`` (m, in [-a_max, a_max]^2) in the env's move frame."""
        tensordict["action", "discrete"] = scheduled
        tensordict["action", "params"] = action_params(self.env, scheduled, tensordict["uav_position"], move, delta)
        return tensordict


def action_params(env: RISUAVEnv, scheduled, position, move, delta) -> torch.Tensor:
    """The env's parameter vector (*batch, *E, 3 N) of the actions that schedule ``scheduled``
    (*batch, *E), fly ``move`` (..., 2), m, in [-a_max, a_max]^2 from ``position`` (broadcast to
    ``move``) and charge ``delta`` s: the scheduled device's block set in the env's move frame,
    the other blocks zero."""
    n = env.config.n_devices
    block = torch.cat([env.block_move_of(scheduled, position, move), delta[..., None]], -1)
    params = torch.zeros(*scheduled.shape, n, PARAMS_PER_DEVICE, device=move.device)
    params.scatter_(-2, scheduled[..., None, None].expand(*scheduled.shape, 1, PARAMS_PER_DEVICE), block[..., None, :])
    return params.flatten(-2)


class RandomPolicy(RulePolicy):
    """Uniform device, move and charging time (the paper's Random method, with phase ``random``)."""

    in_keys = ["uav_position"]

    @staticmethod
    def options(algo, seed: int) -> dict:
        return {"seed": seed}

    def __init__(self, env: RISUAVEnv, seed: int | None = None):
        super().__init__(env)
        self.generator = torch.Generator(device=env.device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write a uniformly random device, move and charging time."""
        cfg, shape = self.config, tensordict["uav_position"].shape[:-1]
        dev = tensordict.device
        scheduled = torch.randint(cfg.n_devices, shape, generator=self.generator, device=dev)
        move = (torch.rand(*shape, 2, generator=self.generator, device=dev) * 2 - 1) * cfg.a_max
        delta = torch.rand(shape, generator=self.generator, device=dev) * cfg.t_d
        return self._write(tensordict, scheduled, move, delta)


class FixedPolicy(RulePolicy):
    """The paper's Fixed method: back and forth along the area's diagonal at the maximum-endurance
    speed of the propulsion model (Eq. 13), charging time ``charge_time`` s, round-robin schedule.

    The target at slot t is the point v t along the diagonal from (0, 0), folded back at the far
    corner; the move is the step to the next target (clipped to a_max per axis).
    """

    in_keys = ["uav_position", "slot"]

    def __init__(self, env: RISUAVEnv, charge_time: float = 0.5):
        super().__init__(env)
        cfg = self.config
        if not 0 <= charge_time <= cfg.t_d:
            raise ValueError(f"charge_time={charge_time} is invalid: allowed [0, t_d={cfg.t_d}]")
        self.charge_time = charge_time
        self.speed = max_endurance_speed(cfg)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the next diagonal move, the fixed charging time and the round-robin device."""
        cfg = self.config
        position, slot = tensordict["uav_position"], tensordict["slot"]
        length = math.hypot(cfg.x_max, cfg.y_max)
        travelled = (slot + 1).to(position.dtype) * self.speed * cfg.t_d
        along = length - (travelled % (2 * length) - length).abs()  # triangle wave in [0, length]
        target = along[..., None] * torch.tensor([cfg.x_max, cfg.y_max], device=position.device) / length
        move = (target - position).clamp(-cfg.a_max, cfg.a_max)
        scheduled = slot % cfg.n_devices
        delta = torch.full(slot.shape, self.charge_time, device=position.device)
        return self._write(tensordict, scheduled, move, delta)


@dataclass
class GreedySettings(MethodSettings):
    """``algo.*`` of Greedy (``conf/algo/greedy.yaml``): its two switches."""

    ris_waypoint: bool = setting(BOOLEAN)
    schedule: str = setting(one_of(*GREEDY_SCHEDULES))


class GreedyPolicy(RulePolicy):
    """Fly to where the oldest device can upload, schedule whoever can, charge the rest of the slot.

    From the mean channel (path loss only, phases aligned) at a position, a device needs
    tau_n = ``margin`` Z_min / rate_n seconds and tau_n P_D joules to upload; it can upload
    there if tau_n <= t_d and its buffer holds that energy. The target is the device of largest
    AoI that can upload from directly above it (any device if none can); the UAV flies toward
    the target, or toward the serving RIS when the target can upload from above the RIS and the
    RIS is nearer. The device of largest AoI that can upload from the new position is scheduled
    with delta = t_d - tau_n; if there is none, the UAV charges for the whole slot.

    Two switches take its parts away (docs/agents.md measures what each is worth):
    ``ris_waypoint=False`` always flies toward the target device; ``schedule="target"``
    schedules the target itself (charging for the whole slot if it cannot upload), the learners'
    structure in the ``toward`` move frame: fly toward the device you schedule.
    """

    in_keys = ["uav_position", "aoi", "energy"]
    settings = GreedySettings

    @staticmethod
    def options(algo, seed: int) -> dict:
        return {"ris_waypoint": algo.ris_waypoint, "schedule": algo.schedule}

    def __init__(self, env: RISUAVEnv, margin: float = 2.0, ris_waypoint: bool = True, schedule: str = "ready"):
        super().__init__(env)
        if not margin >= 1.0:
            raise ValueError(f"margin={margin} is invalid: allowed >= 1")
        check("schedule", schedule, rules_of(self.settings)["schedule"])
        self.margin, self.ris_waypoint, self.schedule = margin, ris_waypoint, schedule

    def _upload_time(self, position: torch.Tensor) -> torch.Tensor:
        return upload_time(self.config, self.env.device_positions, self.env.ris_positions, position, self.margin)

    def own_upload_time(self, points: torch.Tensor) -> torch.Tensor:
        """Each device's upload time (..., N) from its own point ``points`` (..., N, 2)."""
        env = self.env
        return upload_time_from_own_point(self.config, env.device_positions, env.ris_positions, points, self.margin)

    def can_upload(self, upload_time: torch.Tensor, energy: torch.Tensor) -> torch.Tensor:
        """Whether each device can upload within the slot (`can_upload`)."""
        return can_upload(self.config, upload_time, energy)

    def waypoints(self, position: torch.Tensor, energy: torch.Tensor) -> torch.Tensor:
        """Where (..., N, 2), m, the UAV at ``position`` (..., 2) flies when device n is the target:
        the device, or its serving RIS when n can upload from above the RIS and the RIS is nearer."""
        cfg, env = self.config, self.env
        devices = env.device_positions.expand(*position.shape[:-1], cfg.n_devices, 2)
        if not self.ris_waypoint or cfg.phase == "off":
            return devices
        ris = serving_ris(with_height(devices, 0.0), env.ris_positions[..., None, :, :])[..., :2]
        from_ris = self.can_upload(self.own_upload_time(ris), energy)
        nearer = distance(ris, position[..., None, :]) < distance(devices, position[..., None, :])
        return torch.where((from_ris & nearer)[..., None], ris, devices)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the greedy device, move and charging time (see the class docstring)."""
        position, aoi, energy = tensordict["uav_position"], tensordict["aoi"], tensordict["energy"]
        scheduled, move, delta = self.decide(position, aoi, energy, self.waypoints(position, energy))
        return self._write(tensordict, scheduled, move, delta)

    def target_priority(self, position, aoi, waypoints) -> torch.Tensor:
        """Each device's priority (..., N) as the target, >= 0: Greedy's is its AoI."""
        return aoi

    def decide(self, position, aoi, energy, waypoints) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Greedy's (scheduled device, move (..., 2) in m, charging time) from the state and the
        ``waypoints`` (..., N, 2) of `waypoints`."""
        cfg, env = self.config, self.env
        unavailable = torch.full_like(aoi, -1.0)
        overhead = self.own_upload_time(env.device_positions)
        ready = self.can_upload(overhead, energy)
        priority = self.target_priority(position, aoi, waypoints)
        target = torch.where(ready | ~ready.any(-1, keepdim=True), priority, unavailable).argmax(-1)
        waypoint = waypoints.gather(-2, target[..., None, None].expand(*target.shape, 1, 2))
        move = (waypoint.squeeze(-2) - position).clamp(-cfg.a_max, cfg.a_max)
        upload_time = self._upload_time((position + move)[..., None, :])[..., 0, :]
        can_upload = self.can_upload(upload_time, energy)
        if self.schedule == "target":
            scheduled, uploads = target, can_upload.gather(-1, target[..., None]).squeeze(-1)
        else:
            uploads = can_upload.any(-1)
            scheduled = torch.where(uploads, torch.where(can_upload, aoi, unavailable).argmax(-1), target)
        tau = upload_time.gather(-1, scheduled[..., None]).squeeze(-1)
        return scheduled, move, charging_time(cfg, tau, uploads)

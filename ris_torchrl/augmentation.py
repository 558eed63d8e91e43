"""Test-time symmetry augmentation of a policy over Greedy's candidate actions: the symmetries of
the area map a state, its layout and its RISs to an equivalent one (distances, and so the mean
channels and Greedy's candidates, unchanged); the policy scores the candidates in every view and
the views' log-probabilities are averaged (as POMO's x8 augmentation does for routing), and with
several trained runs (an ensemble) every run's too."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import torch
from tensordict import TensorDictBase

from .envs.ris_uav import RISUAVEnv
from .modules.ppo import candidate_action
from .policies.heuristics import RulePolicy
from .policies.rollout import BASE, HEURISTIC_BASES, base_policy
from .rules import setting
from .schemas import MethodSettings

PolicySource = str | Callable[[RISUAVEnv], Callable]  # a trained run's directory, or env -> policy
POSITIONS = ("uav_position", "device_positions", "ris_positions")  # the state's points, mapped in each view
STATE_KEYS = (*POSITIONS, "aoi", "energy", "slot")


def symmetries(x_max: float, y_max: float) -> list[Callable[[torch.Tensor], torch.Tensor]]:
    """The maps of the area [0, x_max] x [0, y_max] onto itself that keep distances, identity
    first: the four reflections of a rectangle, and on a square also the transposes (eight in all,
    the dihedral group of the square). Each takes points (..., 2) or (..., 3) (height kept)."""

    def make(flip_x: bool, flip_y: bool, transpose: bool):
        def apply(points: torch.Tensor) -> torch.Tensor:
            x, y = points[..., 0], points[..., 1]
            if transpose:
                x, y = y, x
            x = x_max - x if flip_x else x
            y = y_max - y if flip_y else y
            return torch.cat([torch.stack([x, y], -1), points[..., 2:]], -1)

        return apply

    transposes = (False, True) if x_max == y_max else (False,)
    return [make(fx, fy, t) for t in transposes for fx in (False, True) for fy in (False, True)]


RUNS = (
    lambda v: BASE[0](v) or (isinstance(v, list) and len(v) > 0 and all(BASE[0](item) for item in v)),
    "a trained run's directory (a policy over Greedy's candidates) or a non-empty list of them",
)


@dataclass
class SymmetricSettings(MethodSettings):
    """``algo.*`` of the symmetric policy (``conf/algo/symmetric.yaml``)."""

    base: Any = setting(RUNS)  # one run, or a list of runs (an ensemble)


class SymmetricPolicy(RulePolicy):
    """The trained policy of run ``base`` (over Greedy's candidates: ``hppo_candidates``, the
    generalist), or of each run of a list of them, evaluated in every `symmetries` view of the
    state at once, one batch; the candidate of the largest mean log-probability over the views
    (and the runs) is taken. One network evaluation of 8 x the batch per run and decision on a
    square area."""

    in_keys = list(STATE_KEYS)
    settings = SymmetricSettings

    @staticmethod
    def options(algo, seed: int) -> dict:
        return {"base": algo.base}

    def __init__(self, env: RISUAVEnv, base: PolicySource | Sequence[PolicySource]):
        super().__init__(env)
        bases = [base] if isinstance(base, str) or callable(base) else list(base)
        for one in bases:
            if isinstance(one, str) and one in HEURISTIC_BASES:
                raise ValueError(
                    f"base={one!r} is invalid: allowed a trained run's directory (a policy over candidates)"
                )
        self.maps = symmetries(env.config.x_max, env.config.y_max)
        self.make_policies = [base_policy(one, env) if isinstance(one, str) else one for one in bases]
        self._views = None

    def views(self) -> tuple[RISUAVEnv, list[Callable]]:
        """The env of batch (views, *batch) holding every view's layout and RISs, and each run's policy on it."""
        env, count = self.env, len(self.maps)
        if self._views is None or self._views[0].batch_size[1:] != env.batch_size:
            config = env.config.replace(resample_layout=True, resample_ris=True)
            views = RISUAVEnv(config, batch_size=(count, *env.batch_size), device=env.device)
            self._views = views, [make_policy(views) for make_policy in self.make_policies]
        views = self._views[0]
        devices = env.device_positions.expand(*env.batch_size, -1, -1)
        ris = env.ris_positions.expand(*env.batch_size, -1, -1)
        views.set_layout(torch.stack([g(devices) for g in self.maps]), torch.stack([g(ris) for g in self.maps]))
        return self._views

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the candidate of the best mean log-probability over the views and the runs."""
        views, policies = self.views()
        state = tensordict.select(*STATE_KEYS).unsqueeze(0).expand(len(self.maps), *tensordict.batch_size).clone()
        for key in POSITIONS:
            state[key] = torch.stack([g(tensordict[key]) for g in self.maps])
        scored = [policy(state.clone()) for policy in policies]
        best = torch.stack([torch.log_softmax(one["logits"], -1).mean(0) for one in scored]).mean(0).argmax(-1)
        original = scored[0][0]  # the identity's candidates (every run's the same): the env's own frame
        discrete, params = candidate_action(original["candidates", "discrete"], original["candidates", "params"], best)
        tensordict["action", "discrete"], tensordict["action", "params"] = discrete, params
        return tensordict

"""Test-time symmetry augmentation of a policy over Greedy's candidate actions: the symmetries of
the area map a state, its layout and its RISs to an equivalent one (distances, and so the mean
channels and Greedy's candidates, unchanged); the policy scores the candidates in every view and
the views' log-probabilities are averaged (as POMO's x8 augmentation does for routing)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase

from .envs.ris_uav import RISUAVEnv
from .modules.ppo import candidate_action
from .policies.heuristics import RulePolicy
from .policies.rollout import BASE, HEURISTIC_BASES, base_policy
from .rules import setting, with_words
from .schemas import MethodSettings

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


@dataclass
class SymmetricSettings(MethodSettings):
    """``algo.*`` of the symmetric policy (``conf/algo/symmetric.yaml``)."""

    base: str = setting(with_words(BASE, "a trained run's directory (a policy over Greedy's candidates)"))


class SymmetricPolicy(RulePolicy):
    """The trained policy of run ``base`` (over Greedy's candidates: ``hppo_candidates``, the
    generalist) evaluated in every `symmetries` view of the state at once, one batch; the candidate
    of the largest mean log-probability over the views is taken. One network evaluation of 8 x the
    batch per decision on a square area."""

    in_keys = list(STATE_KEYS)
    settings = SymmetricSettings

    @staticmethod
    def options(algo, seed: int) -> dict:
        return {"base": algo.base}

    def __init__(self, env: RISUAVEnv, base: str | Callable[[RISUAVEnv], Callable]):
        super().__init__(env)
        if isinstance(base, str):
            if base in HEURISTIC_BASES:
                raise ValueError(
                    f"base={base!r} is invalid: allowed a trained run's directory (a policy over candidates)"
                )
            base = base_policy(base, env)
        self.maps = symmetries(env.config.x_max, env.config.y_max)
        self.make_policy, self._views = base, None

    def views(self) -> tuple[RISUAVEnv, Callable]:
        """The env of batch (views, *batch) holding every view's layout and RISs, and the policy on it."""
        env, count = self.env, len(self.maps)
        if self._views is None or self._views[0].batch_size[1:] != env.batch_size:
            config = env.config.replace(resample_layout=True, resample_ris=True)
            views = RISUAVEnv(config, batch_size=(count, *env.batch_size), device=env.device)
            self._views = views, self.make_policy(views)
        views = self._views[0]
        devices = env.device_positions.expand(*env.batch_size, -1, -1)
        ris = env.ris_positions.expand(*env.batch_size, -1, -1)
        views.set_layout(torch.stack([g(devices) for g in self.maps]), torch.stack([g(ris) for g in self.maps]))
        return self._views

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the candidate of the best mean log-probability over the views."""
        views, policy = self.views()
        state = tensordict.select(*STATE_KEYS).unsqueeze(0).expand(len(self.maps), *tensordict.batch_size).clone()
        for key in POSITIONS:
            state[key] = torch.stack([g(tensordict[key]) for g in self.maps])
        scored = policy(state)
        best = torch.log_softmax(scored["logits"], -1).mean(0).argmax(-1)
        original = scored[0]  # the identity's candidates: the actions in the env's own frame
        discrete, params = candidate_action(original["candidates", "discrete"], original["candidates", "params"], best)
        tensordict["action", "discrete"], tensordict["action", "params"] = discrete, params
        return tensordict

"""Gymnasium view of one RIS-UAV system with the conventional parameterised-action space.

``gymnasium.make("ris_torchrl:RISUAV-v0", config=SystemConfig(...))`` gives
``Tuple(Discrete(N), Tuple(Box(3), ..., Box(3)))`` actions, block n = (a_x [m], a_y [m], delta [s]),
and the normalised observation of Eq. (23); ``info`` carries the raw state and slot metrics.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces

from .config import SystemConfig
from .ris_uav import PARAMS_PER_DEVICE, RISUAVEnv

INFO_KEYS = ("uav_position", "aoi", "energy", "uav_energy", "aoi_mean", "uploaded", "clipped")


class RISUAVGymEnv(gym.Env):
    """A single (unbatched) `RISUAVEnv` behind the gymnasium API."""

    metadata = {"render_modes": []}

    def __init__(self, config: SystemConfig | None = None, **overrides):
        config = config if config is not None else SystemConfig()
        self.config = config.replace(**overrides) if overrides else config
        self._env = RISUAVEnv(self.config)
        n, cfg = self.config.n_devices, self.config
        low, high = (bound.numpy().astype(np.float32) for bound in RISUAVEnv.block_bounds(cfg))
        self.action_space = spaces.Tuple(
            (
                spaces.Discrete(n),
                spaces.Tuple(tuple(spaces.Box(low, high, dtype=np.float32) for _ in range(n))),
            )
        )
        obs_spec = self._env.observation_spec["observation"]
        self.observation_space = spaces.Box(obs_spec.space.low.numpy(), obs_spec.space.high.numpy(), dtype=np.float32)
        self._state = None

    def reset(self, *, seed: int | None = None, options=None):
        """Start an episode (``seed`` reseeds the env); returns (observation, info)."""
        super().reset(seed=seed)
        if seed is not None:
            self._env.set_seed(seed)
        self._state = self._env.reset()
        return self._state["observation"].numpy(), self._info(self._state)

    def step(self, action):
        """One slot for the tuple action (device n, K parameter blocks of (dx m, dy m, delta s))."""
        discrete, blocks = action
        params = np.concatenate([np.asarray(b, dtype=np.float32).reshape(PARAMS_PER_DEVICE) for b in blocks])
        self._state["action", "discrete"] = torch.as_tensor(int(discrete))
        self._state["action", "params"] = torch.as_tensor(params)
        out = self._env.step(self._state)["next"]
        self._state = out
        return (
            out["observation"].numpy(),
            float(out["reward"]),
            bool(out["terminated"]),
            bool(out["truncated"]),
            self._info(out),
        )

    @staticmethod
    def _info(state) -> dict:
        return {key: state[key].numpy() for key in INFO_KEYS}

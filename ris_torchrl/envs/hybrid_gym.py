"""A TorchRL bridge for gymnasium envs with parameterised (hybrid) action spaces.

TorchRL's ``GymWrapper`` rejects ``Tuple`` action spaces (pytorch/rl issue 1435); this env
exposes them with the layout of `RISUAVEnv`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

_SUPPORTED_ACTIONS = "Tuple(Discrete(K), Tuple(Box(p_1), ..., Box(p_K))) or Tuple(Discrete(K), Box(P))"
_SUPPORTED_OBSERVATIONS = "Box, Discrete, or a Tuple of those (nested Tuples allowed)"


def _finite_box_bounds(box: spaces.Box) -> tuple[np.ndarray, np.ndarray]:
    low, high = box.low.reshape(-1), box.high.reshape(-1)
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise ValueError(f"action parameter Boxes must have finite bounds, got {box}.")
    return low, high


def _check_observation_space(space: spaces.Space) -> None:
    if isinstance(space, spaces.Tuple):
        for part in space.spaces:
            _check_observation_space(part)
    elif not isinstance(space, (spaces.Box, spaces.Discrete)):
        raise ValueError(f"unsupported observation space {space}; supported: {_SUPPORTED_OBSERVATIONS}.")


class HybridGymEnv(EnvBase):
    """A gymnasium env with a hybrid action space as a TorchRL ``EnvBase`` (batch size ()).

    Action space, either layout:

    * ``Tuple(Discrete(K), Tuple(Box(p_1), ..., Box(p_K)))``: one Box per discrete action, or
    * ``Tuple(Discrete(K), Box(P))``: all parameters in one Box (blocks of ``param_sizes``).

    becomes ``("action", "discrete")``: ``Categorical(K)`` and ``("action", "params")``:
    ``Bounded(P)`` with the Boxes' bounds concatenated (Boxes must be bounded). The observation
    space (Box, Discrete, or Tuples of them) is flattened into one float32 ``"observation"``
    vector with gymnasium's ``flatten``: Boxes are raveled, a ``Discrete(n)`` becomes a one-hot
    block of n entries (no spurious order between categories). Rewards go to ``"reward"``
    (shape (1,)), and ``"terminated"``, ``"truncated"`` and ``"done"`` follow gymnasium's flags.

    Args:
        env_or_id: a gymnasium env, or an id for ``gymnasium.make``.

    Keyword Args:
        param_sizes: block sizes (p_1, ..., p_K) for the single-Box layout; defaults to equal
            blocks. The Tuple-of-Boxes layout reads them from the Boxes.
        device: device of the output tensors.
        **make_kwargs: passed to ``gymnasium.make`` when ``env_or_id`` is an id.

    Attributes:
        param_sizes: the block sizes, to pass to the module factories.
    """

    def __init__(
        self,
        env_or_id: gym.Env | str,
        *,
        param_sizes: Sequence[int] | None = None,
        device: torch.device | str = "cpu",
        **make_kwargs: Any,
    ):
        env = gym.make(env_or_id, **make_kwargs) if isinstance(env_or_id, str) else env_or_id
        if not isinstance(env, gym.Env):
            raise ValueError(f"env_or_id must be a gymnasium.Env or an id, got {type(env).__name__}.")
        super().__init__(device=device, batch_size=())
        self._env = env
        low, high = self._parse_action_space(env.action_space, param_sizes)
        _check_observation_space(env.observation_space)
        flat_observation = spaces.flatten_space(env.observation_space)
        obs_low = torch.as_tensor(flat_observation.low, dtype=torch.float32)
        obs_high = torch.as_tensor(flat_observation.high, dtype=torch.float32)
        if torch.isfinite(obs_low).all() and torch.isfinite(obs_high).all():
            observation = Bounded(obs_low, obs_high, obs_low.shape, device=self.device)
        else:
            observation = Unbounded(obs_low.shape, device=self.device)
        self.observation_spec = Composite(observation=observation)
        self.action_spec = Composite(
            action=Composite(
                discrete=Categorical(len(self.param_sizes), device=self.device),
                params=Bounded(
                    torch.as_tensor(low, dtype=torch.float32),
                    torch.as_tensor(high, dtype=torch.float32),
                    (len(low),),
                    device=self.device,
                ),
            )
        )
        self.reward_spec = Unbounded((1,), device=self.device)
        flag = Categorical(2, (1,), dtype=torch.bool, device=self.device)
        self.done_spec = Composite(done=flag, terminated=flag.clone(), truncated=flag.clone())

    def _parse_action_space(self, space: spaces.Space, param_sizes: Sequence[int] | None):
        """Sets the block layout; returns the concatenated parameter bounds."""
        if not (
            isinstance(space, spaces.Tuple)
            and len(space.spaces) == 2
            and isinstance(space.spaces[0], spaces.Discrete)
            and isinstance(space.spaces[1], (spaces.Tuple, spaces.Box))
        ):
            raise ValueError(f"unsupported action space {space}; supported: {_SUPPORTED_ACTIONS}.")
        discrete, parameters = space.spaces
        num_actions = int(discrete.n)
        self._discrete_start = int(discrete.start)
        self._param_space = parameters
        if isinstance(parameters, spaces.Box):
            low, high = _finite_box_bounds(parameters)
            if param_sizes is None:
                if low.size % num_actions:
                    raise ValueError(
                        f"param_sizes must be given: Box({low.size}) does not split into K={num_actions} equal blocks."
                    )
                param_sizes = (low.size // num_actions,) * num_actions
        else:
            boxes = parameters.spaces
            if len(boxes) != num_actions or not all(isinstance(b, spaces.Box) for b in boxes):
                raise ValueError(
                    f"unsupported action space {space}: the parameter Tuple must hold one Box per "
                    f"discrete action (K={num_actions}); supported: {_SUPPORTED_ACTIONS}."
                )
            if param_sizes is not None:
                raise ValueError("param_sizes comes from the Boxes of a Tuple of Boxes; omit it.")
            bounds = [_finite_box_bounds(box) for box in boxes]
            low = np.concatenate([box_low for box_low, _ in bounds])
            high = np.concatenate([box_high for _, box_high in bounds])
            param_sizes = [box_low.size for box_low, _ in bounds]
        param_sizes = tuple(int(size) for size in param_sizes)
        if len(param_sizes) != num_actions or min(param_sizes) < 0 or sum(param_sizes) != low.size:
            raise ValueError(
                f"param_sizes must hold K={num_actions} non-negative sizes summing to P={low.size}, got {param_sizes}."
            )
        self.param_sizes = param_sizes
        return low, high

    def _gym_action(self, discrete: int, params: np.ndarray):
        index = discrete + self._discrete_start
        if isinstance(self._param_space, spaces.Box):
            return index, params.reshape(self._param_space.shape).astype(self._param_space.dtype)
        blocks = np.split(params, np.cumsum(self.param_sizes)[:-1])
        return index, tuple(
            block.reshape(box.shape).astype(box.dtype) for block, box in zip(blocks, self._param_space.spaces)
        )

    def _observation(self, observation) -> torch.Tensor:
        flat = spaces.flatten(self._env.observation_space, observation)
        return torch.as_tensor(np.asarray(flat, dtype=np.float32), device=self.device)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        observation, _ = self._env.reset()
        return TensorDict(observation=self._observation(observation), device=self.device)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        discrete = int(tensordict.get(("action", "discrete")))
        params = tensordict.get(("action", "params")).detach().cpu().numpy()
        observation, reward, terminated, truncated, _ = self._env.step(self._gym_action(discrete, params))
        flags = dict(terminated=terminated, truncated=truncated, done=terminated or truncated)
        return TensorDict(
            observation=self._observation(observation),
            reward=torch.tensor([float(reward)], device=self.device),
            **{name: torch.tensor([bool(flag)], device=self.device) for name, flag in flags.items()},
            device=self.device,
        )

    def _set_seed(self, seed: int | None) -> None:
        self._env.reset(seed=seed)
        self._env.action_space.seed(seed)

    def close(self, *, raise_if_closed: bool = True) -> None:
        """Close the wrapped gymnasium env and this one."""
        self._env.close()
        super().close(raise_if_closed=raise_if_closed)

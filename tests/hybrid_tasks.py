"""Small hybrid-action tasks shared by the tests."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from tensordict import TensorDict
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase


class HybridBandit(EnvBase):
    """A batched one-step contextual bandit with a hybrid action and a known optimum.

    The context is s ~ U[-1, 1]^2. Discrete action k with parameter block x_k earns
    r = 1 + 0.5 <w_k, s> - 2 mean_j (u_kj - u*_kj(s))^2, where u = x rescaled to [-1, 1],
    w_k = (cos 2 pi k / K, sin 2 pi k / K) and u*_i(s) = 0.6 (cos phi_i s_0 + sin phi_i s_1) with
    phi_i = 1 + 2.3 i for parameter entry i. The optimum in state s is max_k 1 + 0.5 <w_k, s>,
    reached with u = u*(s). Entry i has physical bounds [-(i + 1), 2 (i + 1)] (mixed scales).
    Every episode lasts one step.
    """

    def __init__(self, num_envs: int = 64, param_sizes=(1, 2, 1)):
        super().__init__(batch_size=(num_envs,))
        self.param_sizes = tuple(param_sizes)
        num_actions, num_params = len(param_sizes), sum(param_sizes)
        entries = torch.arange(num_params, dtype=torch.float32)
        self.low, self.high = -(entries + 1), 2 * (entries + 1)
        angles = 2 * math.pi * torch.arange(num_actions) / num_actions
        self.action_directions = torch.stack([angles.cos(), angles.sin()], -1)
        phases = 1 + 2.3 * entries
        self.target_directions = torch.stack([phases.cos(), phases.sin()], -1)
        owner = torch.repeat_interleave(torch.arange(num_actions), torch.tensor(param_sizes))
        self.block_mask = (owner == torch.arange(num_actions).unsqueeze(-1)).float()
        self.generator = torch.Generator().manual_seed(0)
        self.observation_spec = Composite(observation=Bounded(-1, 1, (num_envs, 2)), shape=(num_envs,))
        self.action_spec = Composite(
            action=Composite(
                discrete=Categorical(num_actions, (num_envs,)),
                params=Bounded(self.low.expand(num_envs, -1), self.high.expand(num_envs, -1), (num_envs, num_params)),
                shape=(num_envs,),
            ),
            shape=(num_envs,),
        )
        self.reward_spec = Unbounded((num_envs, 1))

    def sample_contexts(self, n: int) -> torch.Tensor:
        return 2 * torch.rand(n, 2, generator=self.generator) - 1

    def base_values(self, observation: torch.Tensor) -> torch.Tensor:
        """1 + 0.5 <w_k, s> for every k, shape (n, K)."""
        return 1 + 0.5 * observation @ self.action_directions.T

    def optimal_reward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.base_values(observation).max(-1).values

    def reward(self, observation, discrete, params) -> torch.Tensor:
        unit = 2 * (params - self.low) / (self.high - self.low) - 1
        best_unit = 0.6 * observation @ self.target_directions.T
        sizes = self.block_mask.sum(-1).clamp_min(1)
        penalties = 2 * ((unit - best_unit) ** 2) @ self.block_mask.T / sizes
        values = self.base_values(observation) - penalties
        return values.gather(-1, discrete.unsqueeze(-1)).squeeze(-1)

    def _reset(self, tensordict=None, **kwargs):
        return TensorDict(observation=self.sample_contexts(self.batch_size[0]), batch_size=self.batch_size)

    def _step(self, tensordict):
        observation = tensordict["observation"]
        reward = self.reward(observation, tensordict["action", "discrete"], tensordict["action", "params"])
        ones = torch.ones(*self.batch_size, 1, dtype=torch.bool)
        return TensorDict(
            observation=self.sample_contexts(self.batch_size[0]),
            reward=reward.unsqueeze(-1),
            done=ones,
            terminated=ones.clone(),
            batch_size=self.batch_size,
        )

    def _set_seed(self, seed):
        self.generator.manual_seed(seed)


class ToyHybridGym(gym.Env):
    """A gymnasium env with a parameterised action space in either tuple layout.

    Observation: ``Tuple(Box(-1, 1, (2,)), Discrete(3))``. Action: ``Discrete(3)`` with blocks
    of sizes (1, 2, 1), as a Tuple of Boxes (``layout="tuple"``) or one Box (``layout="box"``).
    The reward is the sum of the chosen block; episodes terminate after 5 steps. The last
    action received is kept in ``last_action``.
    """

    def __init__(self, layout: str = "tuple"):
        self.observation_space = spaces.Tuple((spaces.Box(-1, 1, (2,)), spaces.Discrete(3)))
        boxes = (spaces.Box(0, 1, (1,)), spaces.Box(-2, 2, (2,)), spaces.Box(-1, 1, (1,)))
        if layout == "tuple":
            parameters = spaces.Tuple(boxes)
        else:
            parameters = spaces.Box(np.concatenate([b.low for b in boxes]), np.concatenate([b.high for b in boxes]))
        self.action_space = spaces.Tuple((spaces.Discrete(3), parameters))
        self.layout = layout
        self.last_action = None
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.steps = 0
        return self._observation(), {}

    def _observation(self):
        return (self.np_random.uniform(-1, 1, 2).astype(np.float32), int(self.np_random.integers(3)))

    def step(self, action):
        self.last_action = action
        discrete, parameters = action
        block = parameters[discrete] if self.layout == "tuple" else np.split(parameters, [1, 3])[discrete]
        self.steps += 1
        return self._observation(), float(np.sum(block)), self.steps >= 5, False, {}


def make_specs(param_sizes, observation_size: int = 5, action_key="action"):
    """Observation and hybrid action specs with distinct bounds per parameter entry."""
    num_params = sum(param_sizes)
    entries = torch.arange(num_params, dtype=torch.float32)
    low, high = -(entries + 1), 10 * (entries + 1)
    observation_spec = Composite(observation=Unbounded((observation_size,)))
    action_spec = Composite(
        {action_key: Composite(discrete=Categorical(len(param_sizes)), params=Bounded(low, high, (num_params,)))}
    )
    return observation_spec, action_spec


def random_transitions(observation_spec, action_spec, n: int, terminated=None) -> TensorDict:
    """n random transitions with the default keys; ``terminated`` defaults to all False."""
    terminated = torch.zeros(n, 1, dtype=torch.bool) if terminated is None else terminated
    return TensorDict(
        {
            "observation": observation_spec["observation"].rand((n,)),
            "action": action_spec["action"].rand((n,)),
            "next": {
                "observation": observation_spec["observation"].rand((n,)),
                "reward": torch.randn(n, 1),
                "done": terminated.clone(),
                "terminated": terminated,
            },
        },
        batch_size=[n],
    )

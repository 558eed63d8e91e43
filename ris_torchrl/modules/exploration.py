"""Epsilon-greedy exploration for hybrid actions, in the style of TorchRL's ``EGreedyModule``."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey, unravel_key
from torchrl.data import TensorSpec
from torchrl.envs.utils import ExplorationType, exploration_type

from .layout import hybrid_action_spec, param_bounds


class HybridEGreedyModule(TensorDictModuleBase):
    """Replaces a greedy hybrid action by a uniformly random one with probability epsilon.

    A random action draws the discrete index uniformly in [0, K) and, if ``random_params``,
    every parameter uniformly in its [low, high] (else it keeps the actor's parameters, which
    then carry every block's proposal to the randomly chosen one). The other actions keep their
    discrete choice and, if ``param_noise_std`` > 0, get Gaussian noise on the parameters
    (standard deviation in units of the half range, then clipped to the bounds). Epsilon decays
    linearly from ``eps_init`` to ``eps_end`` over ``annealing_num_steps`` calls of `step`. Acts
    only under ``ExplorationType.RANDOM`` (TorchRL's default), like ``EGreedyModule``. (Our own
    module: ``EGreedyModule`` redraws a whole action from ``spec.rand()``, not the discrete
    index alone, and knows no P-DDPG scores.)

    Args:
        spec: the hybrid action spec (``env.action_spec`` or its ``"action"`` entry).
        eps_init: initial epsilon.
        eps_end: final epsilon.
        annealing_num_steps: steps (frames, if ``step(frames)`` is called per batch) to ``eps_end``.

    Keyword Args:
        param_noise_std: Gaussian noise on the kept parameters, fraction of the half range.
        random_params: random actions also draw the parameters uniformly (P-DQN's exploration).
        action_key: root key of the hybrid action.
        scores_key: for P-DDPG: the actor's discrete scores. Random actions then draw the scores
            uniformly in [-1, 1] and the discrete index is their argmax, so the stored scores
            agree with the executed action.
        device: device of the buffers.

    Examples:
        >>> from tensordict.nn import TensorDictSequential
        >>> explore = HybridEGreedyModule(env.action_spec, eps_init=1.0, eps_end=0.05, annealing_num_steps=10_000)
        >>> policy = TensorDictSequential(modules.policy, explore)  # modules: make_pdqn_modules(...)
        >>> rollout = env.rollout(10, policy)
        >>> explore.step(rollout.numel())  # anneal epsilon by the frames collected
    """

    def __init__(
        self,
        spec: TensorSpec,
        eps_init: float = 1.0,
        eps_end: float = 0.05,
        annealing_num_steps: int = 1000,
        *,
        param_noise_std: float = 0.0,
        random_params: bool = True,
        action_key: NestedKey = "action",
        scores_key: NestedKey | None = None,
        device: torch.device | None = None,
    ):
        if not 0 <= eps_end <= eps_init <= 1:
            raise ValueError(f"need 0 <= eps_end <= eps_init <= 1, got {eps_init=} and {eps_end=}.")
        if annealing_num_steps < 1:
            raise ValueError(f"annealing_num_steps must be >= 1, got {annealing_num_steps}.")
        if param_noise_std < 0:
            raise ValueError(f"param_noise_std must be >= 0, got {param_noise_std}.")
        super().__init__()
        self.discrete_key = unravel_key((action_key, "discrete"))
        self.params_key = unravel_key((action_key, "params"))
        self.scores_key = scores_key
        self.in_keys = [self.discrete_key, self.params_key] + ([scores_key] if scores_key else [])
        self.out_keys = list(self.in_keys)
        spec = hybrid_action_spec(spec, action_key)
        low, high = param_bounds(spec)
        self.num_actions = spec["discrete"].n
        self.annealing_num_steps = annealing_num_steps
        self.param_noise_std = param_noise_std
        self.random_params = random_params
        self.register_buffer("low", low.to(device))
        self.register_buffer("high", high.to(device))
        self.register_buffer("eps_init", torch.tensor(float(eps_init), device=device))
        self.register_buffer("eps_end", torch.tensor(float(eps_end), device=device))
        self.register_buffer("eps", torch.tensor(float(eps_init), device=device))

    def step(self, frames: int = 1) -> None:
        """Advances the linear epsilon schedule by ``frames`` steps."""
        decrement = frames * (self.eps_init - self.eps_end) / self.annealing_num_steps
        self.eps.copy_(torch.maximum(self.eps_end, self.eps - decrement))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Replace the greedy action by a random one with probability epsilon (random exploration only)."""
        if exploration_type() not in (ExplorationType.RANDOM, None):
            return tensordict
        discrete = tensordict.get(self.discrete_key)
        params = tensordict.get(self.params_key)
        explore = torch.rand(discrete.shape, device=self.eps.device) < self.eps
        if self.param_noise_std > 0:
            noise = torch.randn_like(params) * self.param_noise_std * (self.high - self.low) / 2
            params = torch.clamp(params + noise, self.low, self.high)
        if self.random_params:
            random_params = self.low + torch.rand_like(params) * (self.high - self.low)
            params = torch.where(explore.unsqueeze(-1), random_params, params)
        tensordict.set(self.params_key, params)
        if self.scores_key is None:
            random_discrete = torch.randint_like(discrete, self.num_actions)
            tensordict.set(self.discrete_key, torch.where(explore, random_discrete, discrete))
        else:
            scores = tensordict.get(self.scores_key)
            random_scores = 2 * torch.rand_like(scores) - 1
            scores = torch.where(explore.unsqueeze(-1), random_scores, scores)
            tensordict.set(self.scores_key, scores)
            tensordict.set(self.discrete_key, scores.argmax(-1))
        return tensordict

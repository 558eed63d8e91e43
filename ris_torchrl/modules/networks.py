"""Plain ``nn.Module`` networks of P-DQN, MP-DQN and P-DDPG (tensor in, tensor out).

Every network takes physical parameters and rescales them itself: actors squash to the spec's
[low, high], critics feed parameters normalised to [-1, 1] so that mixed units (metres next to
seconds) weigh alike in the first layer.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn
from torchrl.modules import MLP

from .layout import HybridActionLayout, from_unit, to_unit


def _mlp(in_features: int, out_features: int, hidden_sizes: Sequence[int], activation) -> MLP:
    return MLP(
        in_features=in_features,
        out_features=out_features,
        num_cells=list(hidden_sizes),
        activation_class=activation,
    )


class BoundedMLP(nn.Module):
    """x(s) = low + (tanh(f(s)) + 1) (high - low) / 2: an MLP whose output lies in [low, high].

    The forward is a pure function of the observation, so a population of these can be stacked
    with ``TensorDict.from_modules`` and evaluated with ``torch.vmap``. The output layer starts
    with weights of standard deviation ``init_std`` and a bias that puts the initial outputs at
    ``init_output`` (physical units, shape (out,); default mid-range, i.e. zero bias).
    """

    def __init__(
        self,
        in_features: int,
        low: torch.Tensor,
        high: torch.Tensor,
        hidden_sizes: Sequence[int] = (400, 200),
        activation: type[nn.Module] = nn.ReLU,
        init_std: float = 1e-4,
        init_output: torch.Tensor | None = None,
    ):
        super().__init__()
        self.net = _mlp(in_features, low.numel(), hidden_sizes, activation)
        nn.init.normal_(self.net[-1].weight, std=init_std)
        nn.init.zeros_(self.net[-1].bias)
        if init_output is not None:
            unit = to_unit(torch.as_tensor(init_output, dtype=low.dtype), low, high)
            with torch.no_grad():
                self.net[-1].bias.copy_(torch.atanh(unit.clamp(-0.99, 0.99)))
        self.register_buffer("low", low.clone())
        self.register_buffer("high", high.clone())

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        """The bounded output (..., out) for observations (..., in)."""
        return from_unit(torch.tanh(self.net(observation)), self.low, self.high)


class PDDPGActorNet(BoundedMLP):
    """P-DDPG actor (Hausknecht & Stone 2016): K discrete scores in [-1, 1] and all P parameters."""

    def __init__(self, in_features: int, layout: HybridActionLayout, init_params=None, **kwargs):
        ones = torch.ones(layout.num_actions)
        init_output = (
            None if init_params is None else torch.cat([0 * ones, torch.as_tensor(init_params, dtype=ones.dtype)])
        )
        super().__init__(
            in_features,
            torch.cat([-ones, layout.low]),
            torch.cat([ones, layout.high]),
            init_output=init_output,
            **kwargs,
        )
        self.num_actions = layout.num_actions

    def forward(self, observation: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(scores (..., K), parameters (..., P))."""
        out = super().forward(observation)
        return out[..., : self.num_actions], out[..., self.num_actions :]


class ParamQNet(nn.Module):
    """P-DQN critic Q(s, ., x) (Eqs. 29-30): state and all K parameter blocks in, K values out."""

    def __init__(
        self,
        in_features: int,
        layout: HybridActionLayout,
        hidden_sizes: Sequence[int] = (400, 200),
        activation: type[nn.Module] = nn.ReLU,
    ):
        super().__init__()
        in_features += layout.num_params
        self.net = _mlp(in_features, layout.num_actions, hidden_sizes, activation)
        self.register_buffer("low", layout.low.clone())
        self.register_buffer("high", layout.high.clone())

    def forward(self, observation: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Q values (..., K) of the state with all parameter blocks (..., P) in their units."""
        return self.net(torch.cat([observation, to_unit(params, self.low, self.high)], -1))


class MultiPassQNet(ParamQNet):
    """MP-DQN critic (Bester et al. 2019): Q_k sees block k only, so it ignores the other blocks.

    The batch is tiled K times; copy k keeps block k and zeros (the mid-range value after
    normalisation) elsewhere; one forward evaluates all K passes and Q_k is read from pass k.
    """

    def __init__(self, in_features: int, layout: HybridActionLayout, **kwargs):
        super().__init__(in_features, layout, **kwargs)
        self.register_buffer("block_mask", layout.block_mask().float())

    def forward(self, observation: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Q values (..., K): pass k sees parameter block k only."""
        passes = to_unit(params, self.low, self.high).unsqueeze(-2) * self.block_mask
        observation = observation.unsqueeze(-2).expand(*passes.shape[:-1], -1)
        values = self.net(torch.cat([observation, passes], -1))
        return values.diagonal(dim1=-2, dim2=-1)


class StateActionQNet(nn.Module):
    """P-DDPG critic Q(s, scores, x): state, K scores and all parameters in, one value out."""

    def __init__(
        self,
        in_features: int,
        layout: HybridActionLayout,
        hidden_sizes: Sequence[int] = (400, 200),
        activation: type[nn.Module] = nn.ReLU,
    ):
        super().__init__()
        in_features += layout.num_actions + layout.num_params
        self.net = _mlp(in_features, 1, hidden_sizes, activation)
        self.register_buffer("low", layout.low.clone())
        self.register_buffer("high", layout.high.clone())

    def forward(self, observation: torch.Tensor, scores: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Q value (..., 1) of the state, the K scores and the P parameters."""
        unit = to_unit(params, self.low, self.high)
        return self.net(torch.cat([observation, scores, unit], -1))


class Argmax(nn.Module):
    """The index of the largest entry along the last dimension (Eq. 30's argmax_k)."""

    def forward(self, values: torch.Tensor) -> torch.Tensor:
        """Indices (...) of the largest of values (..., K)."""
        return values.argmax(-1)

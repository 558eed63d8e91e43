"""The parameters' distribution of a hybrid action (H-PPO, Fan et al. 2019): TorchRL's
``TanhNormal`` over all P parameters, of which only the chosen discrete action's block reaches
the env, so its log-probability and entropy count that block alone. It is a component of the
hybrid actor's ``CompositeDistribution``, so that TorchRL's ``ClipPPOLoss`` computes the masked
ratio and entropy through the distribution's own ``log_prob`` and ``entropy``."""

from __future__ import annotations

import torch
from torch import distributions as D
from torchrl.modules import TanhNormal

from .layout import HybridActionLayout

BLOCK = ("dist", "params", "block")  # the chosen block (..., P), beside the parameters' loc and scale
ONE_SAMPLE = torch.Size()  # a single draw (torch's default sample shape)


def chosen_block(layout: HybridActionLayout, discrete: torch.Tensor) -> torch.Tensor:
    """Boolean (..., P): True on the parameter block of the chosen discrete action."""
    return layout.block_mask().to(discrete.device)[discrete]


class ChosenBlockTanhNormal(D.Distribution):
    """``TanhNormal(loc, scale, low, high)`` for sampling; ``log_prob`` and ``entropy`` summed over
    the entries of ``block`` (boolean, like ``loc``; None: every entry). The entropy is the
    Gaussian's before the squashing (which has no closed form; the usual stand-in)."""

    arg_constraints: dict = {}
    has_rsample = True

    def __init__(self, loc, scale, low, high, block: torch.Tensor | None = None):
        self.squashed = TanhNormal(loc, scale, low=low, high=high)
        self.block = block
        super().__init__(self.squashed.batch_shape, self.squashed.event_shape, validate_args=False)

    def sample(self, sample_shape=ONE_SAMPLE) -> torch.Tensor:
        return self.squashed.sample(sample_shape)

    def rsample(self, sample_shape=ONE_SAMPLE) -> torch.Tensor:
        return self.squashed.rsample(sample_shape)

    @property
    def deterministic_sample(self) -> torch.Tensor:
        return self.squashed.deterministic_sample

    def _block_sum(self, per_entry: torch.Tensor) -> torch.Tensor:
        if self.block is None:
            return per_entry.sum(-1)
        return torch.where(self.block, per_entry, torch.zeros_like(per_entry)).sum(-1)

    def log_prob(self, value: torch.Tensor) -> torch.Tensor:
        """log pi of the block's parameters (per entry: the Normal's and the squashing's)."""
        per_entry = D.TransformedDistribution(self.squashed.root_dist, self.squashed.transforms).log_prob(value)
        return self._block_sum(per_entry)

    def entropy(self) -> torch.Tensor:
        return self._block_sum(self.squashed.root_dist.entropy())

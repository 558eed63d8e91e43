"""Inverting gradients (Hausknecht & Stone 2016) for bounded actor outputs."""

from __future__ import annotations

import torch


def invert_gradients(ascent: torch.Tensor, action: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """Scales an ascent direction by the room left towards the bound it points to.

    An entry pushing ``action`` up is multiplied by (high - action) / (high - low), one pushing
    it down by (action - low) / (high - low), so updates fade out at the bounds instead of
    saturating there.
    """
    width = high - low
    room = torch.where(ascent > 0, high - action, action - low)
    return ascent * room / width

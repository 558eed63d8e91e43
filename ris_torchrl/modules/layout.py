"""The hybrid action layout: K discrete actions, each owning a block of continuous parameters.

The action is a nested ``Composite`` under ``action_key``: ``"discrete"`` is a ``Categorical(K)``
index and ``"params"`` a ``Bounded`` vector of size P = p_1 + ... + p_K that concatenates the
parameter blocks in physical units (block k at ``[offset_k, offset_k + p_k)``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict.utils import NestedKey
from torchrl.data import Bounded, Categorical, Composite, TensorSpec


def hybrid_action_spec(spec: TensorSpec, action_key: NestedKey = "action") -> Composite:
    """Returns the ``Composite(discrete=..., params=...)`` held in ``spec``.

    ``spec`` may be that composite itself or any composite holding it under ``action_key``
    (``env.action_spec`` or ``env.full_action_spec``).
    """
    if isinstance(spec, Composite):
        if "discrete" in spec.keys() and "params" in spec.keys():
            hybrid = spec
        elif action_key in spec.keys(True):
            hybrid = spec[action_key]
        else:
            hybrid = None
        if (
            isinstance(hybrid, Composite)
            and isinstance(hybrid.get("discrete", None), Categorical)
            and isinstance(hybrid.get("params", None), Bounded)
        ):
            return hybrid
    raise ValueError(
        "action_spec must be a Composite(discrete=Categorical(K), params=Bounded(P)) or a "
        f"Composite holding one under action_key={action_key!r}; got {type(spec).__name__}."
    )


def param_bounds(hybrid_spec: Composite) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-entry (low, high) of the parameters, shape (P,); batched specs give their first row."""
    params = hybrid_spec["params"]
    num_params = params.shape[-1]
    low = params.space.low.reshape(-1, num_params)[0].float()
    high = params.space.high.reshape(-1, num_params)[0].float()
    if not (torch.isfinite(low).all() and torch.isfinite(high).all() and (high > low).all()):
        raise ValueError("the params spec must have finite bounds with high > low everywhere.")
    return low, high


def to_unit(params: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """Maps physical parameters in [low, high] to [-1, 1]."""
    return 2 * (params - low) / (high - low) - 1


def from_unit(unit: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """Maps values in [-1, 1] to physical parameters in [low, high]."""
    return low + (unit + 1) * (high - low) / 2


@dataclass(frozen=True)
class HybridActionLayout:
    """Sizes and bounds of the parameter blocks of a hybrid action.

    Attributes:
        param_sizes: (p_1, ..., p_K), the size of each discrete action's parameter block.
        low, high: per-entry bounds of the concatenated parameters, shape (P,), physical units.
    """

    param_sizes: tuple[int, ...]
    low: torch.Tensor
    high: torch.Tensor

    @property
    def num_actions(self) -> int:
        """K, the number of discrete actions."""
        return len(self.param_sizes)

    @property
    def num_params(self) -> int:
        """P, the total number of parameters."""
        return sum(self.param_sizes)

    @classmethod
    def from_spec(
        cls,
        action_spec: TensorSpec,
        param_sizes: Sequence[int] | None = None,
        action_key: NestedKey = "action",
    ) -> HybridActionLayout:
        """Reads K, P and the bounds from a hybrid action spec.

        ``param_sizes`` defaults to K equal blocks of P / K entries. Batched specs are accepted;
        the bounds of the first batch element are used.
        """
        spec = hybrid_action_spec(action_spec, action_key)
        num_actions = spec["discrete"].n
        num_params = spec["params"].shape[-1]
        if param_sizes is None:
            if num_params % num_actions:
                raise ValueError(
                    f"param_sizes must be given: P={num_params} parameters do not split into "
                    f"K={num_actions} equal blocks."
                )
            param_sizes = (num_params // num_actions,) * num_actions
        param_sizes = tuple(int(size) for size in param_sizes)
        if len(param_sizes) != num_actions:
            raise ValueError(
                f"param_sizes must have one entry per discrete action (K={num_actions}), "
                f"got {len(param_sizes)}: {param_sizes}."
            )
        if min(param_sizes) < 0 or sum(param_sizes) != num_params:
            raise ValueError(f"param_sizes must be non-negative and sum to P={num_params}, got {param_sizes}.")
        return cls(param_sizes, *param_bounds(spec))

    def block_mask(self) -> torch.Tensor:
        """Boolean (K, P) mask; row k is True on block k."""
        owner = torch.repeat_interleave(torch.arange(self.num_actions), torch.tensor(self.param_sizes))
        return owner == torch.arange(self.num_actions).unsqueeze(-1)

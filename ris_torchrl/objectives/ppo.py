"""Hybrid PPO's loss: TorchRL's ``ClipPPOLoss`` with the parameters' log-probability and entropy
masked to the chosen action's block (`ris_torchrl.modules.ppo.masked_log_prob`)."""

from __future__ import annotations

import contextlib

import torch
from tensordict import TensorDictBase
from torchrl.objectives import ClipPPOLoss

from ..modules.layout import HybridActionLayout
from ..modules.ppo import DISCRETE, masked_entropy, masked_log_prob


class HybridPPOLoss(ClipPPOLoss):
    """``ClipPPOLoss`` for a hybrid actor (`ris_torchrl.modules.ppo.make_hybrid_actor`): the
    ratio is pi(k, x_k | s) / pi_old(k, x_k | s), one joint clip as in ``ClipPPOLoss``, and the
    entropy bonus is the categorical's plus the chosen block's Gaussian entropy (the entries of
    the other blocks never reach the env, and counting them would add noise to both).

    Args:
        layout: the hybrid action's block sizes and bounds.

    The other arguments are ``ClipPPOLoss``'s (an ``entropy_coeff`` mapping is keyed by
    ``("action", "discrete_entropy")`` and ``("action", "params_entropy")``).

    It overrides two private hooks of TorchRL 0.14's ``PPOLoss``, ``_get_cur_log_prob`` and
    ``_get_entropy``: no public route masks both. A masking distribution would serve the
    log-probability, but ``composite_entropy`` skips a distribution's own ``entropy()``, and the
    collection path scores each component itself (hence `ris_torchrl.modules.ppo.MaskedLogProb`
    after the actor). ``tests/test_ppo.py`` fails loudly if the hooks change: their signatures,
    and the ratio of exactly 1 before the first step, which holds only if both are called.
    """

    def __init__(self, *args, layout: HybridActionLayout, **kwargs):
        super().__init__(*args, **kwargs)
        self.layout = layout

    def _get_cur_log_prob(self, tensordict: TensorDictBase, params=None):
        params = self.actor_network_params if params is None else params
        functional = self.functional
        with (
            params.to_module(self.actor_network, preserve_module_state=False)
            if functional
            else contextlib.nullcontext()
        ):
            dist = self.actor_network.get_dist(tensordict)
        if tensordict.get(DISCRETE).requires_grad:
            raise RuntimeError(f"tensordict stored {DISCRETE} requires grad.")
        dist.chosen = tensordict.get(DISCRETE)  # for the entropy of the same blocks
        return masked_log_prob(dist, tensordict, self.layout), dist, True

    def _get_entropy(self, dist, adv_shape: torch.Size):
        entropy = masked_entropy(dist, dist.chosen, self.layout)
        entropy.batch_size = adv_shape
        return entropy.unsqueeze(-1)

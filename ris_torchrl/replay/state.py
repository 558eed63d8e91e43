"""Replay-buffer state that loads with ``torch.load(weights_only=True)``.

TorchRL's prioritised sampler keeps its priorities in C++ segment trees, which the safe unpickler
refuses; here they travel as plain tensors of their leaves.
"""

from __future__ import annotations

import copy

import torch
from torchrl.data import ReplayBuffer

TREES = ("_sum_tree", "_min_tree")


def buffer_state_dict(buffer: ReplayBuffer) -> dict:
    """``buffer.state_dict()`` with the sampler's segment trees as tensors of their leaves."""
    state = buffer.state_dict()
    sampler = state["_sampler"]
    for name in TREES:
        if name in sampler:
            sampler[name] = sampler[name][torch.arange(buffer.sampler._max_capacity)]
    return state


def load_buffer_state_dict(buffer: ReplayBuffer, state: dict) -> None:
    """Restore a state written by `buffer_state_dict`."""
    state = dict(state, _sampler=dict(state["_sampler"]))
    sampler = state["_sampler"]
    for name in TREES:
        if name in sampler:
            tree = copy.deepcopy(getattr(buffer.sampler, name))
            leaves = sampler[name]
            tree[torch.arange(leaves.numel())] = leaves
            sampler[name] = tree
    buffer.load_state_dict(state)

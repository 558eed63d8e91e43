"""Replay-buffer state that loads with ``torch.load(weights_only=True)``.

TorchRL's prioritised sampler keeps its priorities in C++ segment trees, which the safe unpickler
refuses; here they travel as plain tensors of their leaves. Only the buffer's public
``state_dict``/``load_state_dict`` and their entries are read.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torchrl.data import ReplayBuffer

TREES = ("_sum_tree", "_min_tree")


def buffer_state_dict(buffer: ReplayBuffer) -> dict:
    """``buffer.state_dict()`` with the sampler's segment trees as tensors of their leaves."""
    state = buffer.state_dict()
    sampler = state["_sampler"]
    for name in TREES:
        if name in sampler:
            sampler[name] = sampler[name][torch.arange(buffer.sampler.max_size)]
    return state


def load_buffer_state_dict(buffer: ReplayBuffer, state: dict) -> None:
    """Restore a state written by `buffer_state_dict`, into a buffer of the same or a larger
    capacity (a resumed run with a larger budget): the stored transitions keep their slots and
    priorities, and the next ones are written after them."""
    state = dict(state, _sampler=dict(state["_sampler"]))
    capacity = buffer.storage.max_size
    rows = state["_storage"]["_storage"]
    saved = next(iter(rows.values())).shape[0] if rows else capacity
    if saved > capacity:
        raise ValueError(f"the replay state holds {saved} slots: allowed at most the buffer's capacity {capacity}")
    if saved < capacity:
        stored = TensorDict().load_state_dict(rows, strict=False)  # the saved rows, (saved, ...)
        grown = torch.cat([stored, stored.new_zeros(capacity - saved).to(stored.device)])
        state["_storage"] = dict(state["_storage"], _storage=grown.state_dict())
        state["_writer"] = dict(state["_writer"], _cursor=state["_storage"]["_len"] % capacity)
    sampler, empty = state["_sampler"], buffer.sampler.state_dict()  # empty: trees of the new capacity
    for name in TREES:
        if name in sampler:
            tree, leaves = empty[name], sampler[name]
            tree[torch.arange(leaves.numel())] = leaves
            sampler[name] = tree
    buffer.load_state_dict(state)

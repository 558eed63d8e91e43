"""Replay buffers with prioritised experience replay (Eqs. 31-33) on TorchRL's storages."""

from .buffers import make_replay_buffer
from .state import buffer_state_dict, load_buffer_state_dict

__all__ = ["buffer_state_dict", "load_buffer_state_dict", "make_replay_buffer"]

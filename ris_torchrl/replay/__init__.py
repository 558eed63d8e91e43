"""Uniform and prioritised replay buffers for the P-DQN family."""

from .buffers import BetaAnnealer, make_replay_buffer

__all__ = ["BetaAnnealer", "make_replay_buffer"]

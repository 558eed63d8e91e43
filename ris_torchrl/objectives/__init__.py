"""Losses of P-DQN / MP-DQN and P-DDPG in TorchRL's ``LossModule`` conventions."""

from .hybrid_actor_critic import HybridActorCriticLoss
from .inverting_gradients import invert_gradients
from .pddpg import PDDPGLoss
from .pdqn import PDQNLoss

__all__ = ["HybridActorCriticLoss", "PDDPGLoss", "PDQNLoss", "invert_gradients"]

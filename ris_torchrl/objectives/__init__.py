"""Losses of P-DQN / MP-DQN, P-DDPG and hybrid PPO in TorchRL's ``LossModule`` conventions, and
the reward they learn from (`learning_reward`)."""

from .hybrid_actor_critic import HybridActorCriticLoss
from .inverting_gradients import invert_gradients
from .pddpg import PDDPGLoss
from .pdqn import PDQNLoss
from .ppo import HybridPPOLoss
from .shaping import learning_reward

__all__ = ["HybridActorCriticLoss", "HybridPPOLoss", "PDDPGLoss", "PDQNLoss", "invert_gradients", "learning_reward"]

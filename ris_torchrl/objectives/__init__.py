"""Losses of P-DQN / MP-DQN and P-DDPG in TorchRL's ``LossModule`` conventions, and the reward
the learners learn from (`learning_reward`); hybrid PPO uses TorchRL's ``ClipPPOLoss`` itself."""

from .hybrid_actor_critic import HybridActorCriticLoss
from .inverting_gradients import invert_gradients
from .pddpg import PDDPGLoss
from .pdqn import PDQNLoss
from .shaping import learning_reward

__all__ = ["HybridActorCriticLoss", "PDDPGLoss", "PDQNLoss", "invert_gradients", "learning_reward"]

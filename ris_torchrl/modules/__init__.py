"""TensorDict modules of P-DQN, MP-DQN and P-DDPG for hybrid (discrete + parameter) actions; hybrid PPO's
in ``modules.ppo``, the attention networks over the devices in ``modules.attention``."""

from .exploration import HybridEGreedyModule
from .factory import PDDPGModules, PDQNModules, make_pddpg_modules, make_pdqn_modules
from .layout import HybridActionLayout, from_unit, hybrid_action_spec, param_bounds, to_unit
from .networks import (
    Argmax,
    BoundedMLP,
    MultiPassQNet,
    ParamQNet,
    PDDPGActorNet,
    StateActionQNet,
)

__all__ = [
    "Argmax",
    "BoundedMLP",
    "HybridActionLayout",
    "HybridEGreedyModule",
    "MultiPassQNet",
    "PDDPGActorNet",
    "PDDPGModules",
    "PDQNModules",
    "ParamQNet",
    "StateActionQNet",
    "from_unit",
    "hybrid_action_spec",
    "make_pddpg_modules",
    "make_pdqn_modules",
    "param_bounds",
    "to_unit",
]

"""ris-torchrl: RIS-assisted UAV data collection with wireless power transfer, in TorchRL."""

import gymnasium

from .envs import RISUAVEnv, SystemConfig

__version__ = "0.1.0"
__all__ = ["RISUAVEnv", "SystemConfig", "__version__"]

if "RISUAV-v0" not in gymnasium.registry:
    gymnasium.register(id="RISUAV-v0", entry_point="ris_torchrl.envs.gym_adapter:RISUAVGymEnv")

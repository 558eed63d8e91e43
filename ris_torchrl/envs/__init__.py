"""The RIS-UAV system model: configuration, channels, phase controllers, energy and the env."""

from .config import SystemConfig
from .hybrid_gym import HybridGymEnv
from .ris_uav import RISUAVEnv, device_layout

__all__ = ["HybridGymEnv", "RISUAVEnv", "SystemConfig", "device_layout"]

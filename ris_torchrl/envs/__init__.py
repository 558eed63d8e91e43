"""The RIS-UAV system model: configuration, channels, phase controllers, energy and the env."""

from .config import SystemConfig
from .ris_uav import RISUAVEnv

__all__ = ["SystemConfig", "RISUAVEnv"]

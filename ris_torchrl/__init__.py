"""ris-torchrl: RIS-assisted UAV data collection with wireless power transfer, in TorchRL."""

import gymnasium

__version__ = "0.1.0"
__all__ = ["RISUAVEnv", "SystemConfig", "__version__"]

if "RISUAV-v0" not in gymnasium.registry:
    gymnasium.register(id="RISUAV-v0", entry_point="ris_torchrl.envs.gym_adapter:RISUAVGymEnv")


def __getattr__(name: str):
    """``RISUAVEnv`` and ``SystemConfig`` on first use: ``import ris_torchrl`` does not load torch
    (so that ``ris-report --help`` answers at once)."""
    if name in ("RISUAVEnv", "SystemConfig"):
        from . import envs

        return getattr(envs, name)
    raise AttributeError(f"module 'ris_torchrl' has no attribute {name!r}")

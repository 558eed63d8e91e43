"""The Hydra configs of ``ris-train``: the YAML groups in this package and the structured
``env`` schema (every `SystemConfig` field, typed and validated)."""


def register_configs() -> None:
    """Register ``env: system`` (the `SystemConfig` dataclass) in Hydra's ConfigStore."""
    from hydra.core.config_store import ConfigStore

    from ..envs import SystemConfig

    ConfigStore.instance().store(group="env", name="system", node=SystemConfig)

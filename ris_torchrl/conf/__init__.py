"""The Hydra configs of ``ris-train``: the YAML groups in this package and the structured
``env`` schema (every `SystemConfig` field, typed and validated)."""

# (group, name) of the structured config: ``conf/config.yaml``'s ``env: system``, `SystemConfig`
SYSTEM_SCHEMA = ("env", "system")


def register_configs() -> None:
    """Register ``env: system`` (the `SystemConfig` dataclass) in Hydra's ConfigStore."""
    from hydra.core.config_store import ConfigStore

    from ..envs import SystemConfig

    group, name = SYSTEM_SCHEMA
    ConfigStore.instance().store(group=group, name=name, node=SystemConfig)

"""Validation of ``ris-train``'s settings before a run starts, and the typed settings a method
receives. A bad value raises one ``ValueError`` naming the key, the value and the allowed range:
the top-level keys, ``test.*`` and ``trainer.*`` by the dataclasses of `ris_torchrl.schemas`, each
method's ``algo.*`` by its class's ``settings`` (and ``check_config`` for checks across settings);
the model's ``env.*`` fields are `SystemConfig`'s. The same dataclasses are the schemas of the
package's YAMLs (Hydra's ConfigStore, `ris_torchrl.train.register_configs`), so a value of the
wrong type fails when the config is composed; a method's settings of its own are typed by
`typed` when its run starts. `run_settings` does both at ``ris-train``'s entry: below it, a run
reads typed settings (`RunSettings`), not the config."""

from __future__ import annotations

import dataclasses

from omegaconf import MISSING, DictConfig, OmegaConf, open_dict

from .envs.config import SystemConfig
from .method import learns, method_class
from .rules import Rule, absent_settings, check, rules_of
from .scenarios import test_systems
from .schemas import HeldOutSettings, LoggerSettings, MethodSettings, TopSettings, TrainerSettings


@dataclasses.dataclass(frozen=True)
class RunSettings:
    """One run's settings, typed once from its composed config (`run_settings`): the method's
    class and its ``algo.*``, the ``trainer.*`` its class reads, the system, the test scenarios
    of ``test.*`` (name -> system), the logger, the seed, the device, ``resume``, and the config
    as ``config.yaml`` holds it (``threads`` and ``portable`` act before it is built, in
    `ris_torchrl.train.main`)."""

    method: type
    algo: MethodSettings
    trainer: TrainerSettings
    system: SystemConfig
    test: dict[str, SystemConfig]
    logger: LoggerSettings
    seed: int
    device: str
    resume: str | None
    config_yaml: str


def run_settings(cfg: DictConfig) -> RunSettings:
    """`check_settings`, then each part of ``cfg`` as its dataclass, then a learner's checks
    across settings (its class's ``check_config``): ``ValueError``, one line, for a value outside
    its range, a missing or unknown key, a test scenario that does not fit."""
    check_settings(cfg)
    cls = method_class(cfg.algo)
    algo, system = typed(method_settings(cls), cfg.algo, "algo", strict=learns(cls)), SystemConfig.from_config(cfg.env)
    if learns(cls):
        cls.check_config(algo, system)
    return RunSettings(
        method=cls,
        algo=algo,
        trainer=typed(trainer_settings(cls), cfg.trainer, "trainer", strict=False),
        system=system,
        test=test_systems(cfg),
        logger=typed(LoggerSettings, cfg.logger, "logger"),
        seed=cfg.seed,
        device=cfg.device,
        resume=cfg.resume,
        config_yaml=OmegaConf.to_yaml(cfg, resolve=True),
    )


def method_settings(cls: type) -> type[MethodSettings]:
    """The ``algo.*`` dataclass of a method class (`MethodSettings` for a policy class that declares none)."""
    return getattr(cls, "settings", MethodSettings)


def trainer_settings(cls: type) -> type[TrainerSettings]:
    """The ``trainer.*`` dataclass of a method class (`TrainerSettings` for a policy that does not learn)."""
    return getattr(cls, "trainer_settings", TrainerSettings)


def check_settings(cfg: DictConfig) -> None:
    """Raise ``ValueError`` for the first setting outside its allowed range: the top-level and
    ``test.*`` keys, then the ``trainer.*`` keys the method reads, then its ``algo.*`` keys."""

    def check_all(prefix: str, settings: type) -> None:
        for key, rule in rules_of(settings).items():
            check_key(f"{prefix}{key}", rule)

    def check_key(key: str, rule: Rule) -> None:
        value = OmegaConf.select(cfg, key, default=None, throw_on_missing=False)
        check(key, OmegaConf.to_container(value) if OmegaConf.is_config(value) else value, rule)

    check_all("", TopSettings)
    if cfg.get("test"):
        check_all("test.", HeldOutSettings)
    cls = method_class(cfg.algo)
    check_all("trainer.", trainer_settings(cls))
    check_all("algo.", method_settings(cls))


def typed(settings: type, node: DictConfig, prefix: str, *, strict: bool = True):
    """The dataclass ``settings`` filled from the config ``node`` (``prefix``: its key, for the
    error): every field from the node (a field with a default may be absent), and (``strict``)
    no key of the node outside the fields; ``ValueError`` (one line) naming the first key that
    is missing or unknown."""
    fields = [field.name for field in dataclasses.fields(settings)]
    values = OmegaConf.to_container(node, resolve=True)
    optional = {f.name for f in dataclasses.fields(settings) if f.default not in (dataclasses.MISSING, MISSING)}
    missing = [name for name in fields if name not in values and name not in optional]
    unknown = [key for key in values if key not in fields] if strict else []
    if missing or unknown:
        key, what = (missing[0], "is missing") if missing else (unknown[0], "is not a setting")
        raise ValueError(f"{prefix}.{key} {what}: allowed the fields of {settings.__name__} ({', '.join(fields)})")
    return settings(**{name: values[name] for name in fields if name in values})


def with_settings_added_since(cfg: DictConfig) -> DictConfig:
    """A run's config with the settings added after it was written set to what the run behaved
    as, so that older runs stay evaluable, resumable and continuable in their sweep: the
    method's ``setting(absent=...)`` values, and every `SystemConfig` field at its default (a
    model switch is added with its default as the behaviour before it existed)."""
    added = absent_settings(method_settings(method_class(cfg.algo)))
    with open_dict(cfg.algo):
        for key, value in added.items():
            if key not in cfg.algo:
                cfg.algo[key] = value
    with open_dict(cfg.env):
        for key, value in OmegaConf.to_container(OmegaConf.structured(SystemConfig)).items():
            if key not in cfg.env:
                cfg.env[key] = value
    with open_dict(cfg):
        cfg.portable = cfg.get("portable", False)  # added 2026-12-24; runs before it were not pinned
    return cfg

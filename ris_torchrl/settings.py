"""Validation of ``ris-train``'s settings before a run starts: a bad value raises one
``ValueError`` naming the key, the value and the allowed range. Each config group's settings are
a dataclass of typed fields with their ranges (`ris_torchrl.rules.setting`): the top-level keys,
``test.*`` and ``trainer.*`` here, each method's ``algo.*`` beside its code (its class's
``settings``, and ``check_config`` for checks across settings); the model's ``env.*`` fields are
`SystemConfig`'s. The trainer's and the methods' dataclasses are also the schemas of their YAMLs
(Hydra's ConfigStore, `ris_torchrl.conf.register_configs`), so a value of the wrong type fails
when the config is composed."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf, open_dict

from .envs.config import SystemConfig
from .method import method_class
from .rules import BOOLEAN, SEED, Rule, absent_settings, check, integer, names, nullable, number, rules_of, setting
from .scenarios import SCENARIO_NAMES

REFERENCE_METHODS = ("greedy", "random", "fixed")  # heuristics quick enough to evaluate at every run's end


@dataclass
class TrainerSettings:
    """``trainer.*``: the budget and the protocol of a run (``conf/trainer/*.yaml``)."""

    generations: int = setting(integer(1))
    envs: int = setting(integer(1, 65536))
    updates_per_generation: int = setting(integer(0))
    batch_size: int = setting(integer(1))
    replay_capacity: int = setting(integer(1))
    learning_starts: int = setting(integer(0))
    explore_fraction: float = setting(number(0, 1))
    exploring_starts: bool = setting(BOOLEAN)
    eval_every: int = setting(integer(1))
    eval_episodes: int = setting(integer(1, 65536))
    eval_seed: int = setting(SEED)
    validation_seed: int = setting(SEED)
    checkpoint_every: int = setting(integer(1))
    progress: bool = setting(BOOLEAN)
    references: list[str] = setting(names(*REFERENCE_METHODS))


@dataclass
class TopSettings:
    """The top-level keys with a range (``conf/config.yaml``)."""

    seed: int = setting(SEED)
    threads: int | None = setting(nullable(integer(1, 1024)))


@dataclass
class HeldOutSettings:
    """``test.*``: an experiment's held-out test set (`ris_torchrl.scenarios.test_set`)."""

    layouts: int = setting(integer(0, 10**4))
    first_layout: int = setting(SEED)
    scenarios: list[str] = setting(names(*SCENARIO_NAMES))


def check_settings(cfg: DictConfig) -> None:
    """Raise ``ValueError`` for the first setting outside its allowed range: the top-level and
    ``test.*`` keys, then ``trainer.*``, then the method's ``algo.*`` keys and its own checks."""

    def check_all(prefix: str, settings: type) -> None:
        for key, rule in rules_of(settings).items():
            check_key(f"{prefix}{key}", rule)

    def check_key(key: str, rule: Rule) -> None:
        value = OmegaConf.select(cfg, key, default=None, throw_on_missing=False)
        check(key, OmegaConf.to_container(value) if OmegaConf.is_config(value) else value, rule)

    check_all("", TopSettings)
    if cfg.get("test"):
        check_all("test.", HeldOutSettings)
    check_all("trainer.", TrainerSettings)
    cls = method_class(cfg.algo)
    if hasattr(cls, "settings"):
        check_all("algo.", cls.settings)
    if hasattr(cls, "check_config"):
        cls.check_config(cfg)


def with_settings_added_since(cfg: DictConfig) -> DictConfig:
    """A run's config with the settings added after it was written set to what the run behaved
    as, so that older runs stay evaluable, resumable and continuable in their sweep: the
    method's ``setting(absent=...)`` values, and every `SystemConfig` field at its default (a
    model switch is added with its default as the behaviour before it existed)."""
    cls = method_class(cfg.algo)
    added = absent_settings(cls.settings) if hasattr(cls, "settings") else {}
    with open_dict(cfg.algo):
        for key, value in added.items():
            if key not in cfg.algo:
                cfg.algo[key] = value
    with open_dict(cfg.env):
        for key, value in OmegaConf.to_container(OmegaConf.structured(SystemConfig)).items():
            if key not in cfg.env:
                cfg.env[key] = value
    return cfg

"""Validation of ``ris-train``'s settings before a run starts: a bad value raises one
``ValueError`` naming the key, the value and the allowed range. The top-level, ``trainer.*`` and
``test.*`` ranges are here; each method declares its own ``algo.*`` ranges beside its code (its
class's ``settings`` and ``check_config``); the model's ``env.*`` fields are validated by
`SystemConfig`."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from .method import method_class
from .rules import BOOLEAN, SEED, Rule, check, integer, names, nullable, number
from .scenarios import SCENARIO_NAMES

REFERENCE_METHODS = ("greedy", "random", "fixed")  # heuristics quick enough to evaluate at every run's end
TRAINER = {
    "generations": integer(1),
    "envs": integer(1, 65536),
    "updates_per_generation": integer(0),
    "batch_size": integer(1),
    "replay_capacity": integer(1),
    "learning_starts": integer(0),
    "explore_fraction": number(0, 1),
    "exploring_starts": BOOLEAN,
    "eval_every": integer(1),
    "eval_episodes": integer(1, 65536),
    "eval_seed": SEED,
    "validation_seed": SEED,
    "checkpoint_every": integer(1),
    "progress": BOOLEAN,
    "references": names(*REFERENCE_METHODS),
}
TOP = {"seed": SEED, "threads": nullable(integer(1, 1024))}
TEST = {  # an experiment's held-out test set (ris_torchrl.scenarios.test_set)
    "layouts": integer(0, 10**4),
    "first_layout": SEED,
    "scenarios": names(*SCENARIO_NAMES),
}


def check_settings(cfg: DictConfig) -> None:
    """Raise ``ValueError`` for the first setting outside its allowed range: the top-level and
    ``test.*`` keys, then ``trainer.*``, then the method's ``algo.*`` keys and its own checks."""

    def check_key(key: str, rule: Rule) -> None:
        value = OmegaConf.select(cfg, key, default=None, throw_on_missing=False)
        check(key, OmegaConf.to_container(value) if OmegaConf.is_config(value) else value, rule)

    for key, rule in TOP.items():
        check_key(key, rule)
    for key, rule in TEST.items() if cfg.get("test") else ():
        check_key(f"test.{key}", rule)
    for key, rule in TRAINER.items():
        check_key(f"trainer.{key}", rule)
    cls = method_class(cfg.algo)
    for key, rule in getattr(cls, "settings", {}).items():
        check_key(f"algo.{key}", rule)
    if hasattr(cls, "check_config"):
        cls.check_config(cfg)

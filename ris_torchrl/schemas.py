"""The settings dataclasses of a run, each field typed and with its allowed range
(`ris_torchrl.rules.setting`): every method's ``algo.*`` base, the ``trainer.*`` keys (those of
every method, and those only the replay learners read), the top-level keys and ``test.*``. A
method's own ``algo.*`` dataclass subclasses `MethodSettings` beside its code. A leaf module: it
imports no code of the package's above the rules and the config files."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from .conf import SCENARIO_NAMES
from .rules import BOOLEAN, SEED, integer, names, nullable, number, setting

# the shifted test sets an experiment's test.shifted may name (`ris_torchrl.scenarios.shifted_sets`)
SHIFTED_SETS = ("ris_elsewhere", "clustered", "mixed")
# the heuristics quick enough to evaluate at every run's end (trainer.references)
REFERENCE_METHODS = ("greedy", "random", "fixed", "max_weight", "whittle")


@dataclass
class MethodSettings:
    """The ``algo.*`` keys of every method: its name, its class, its display name. A method's
    settings dataclass adds its own fields, each typed and with its range (`ris_torchrl.rules.setting`)."""

    name: str = MISSING
    method: str = MISSING
    label: str = MISSING


@dataclass
class TrainerSettings:
    """``trainer.*`` that every learner reads: the budget and the protocol of a run (``conf/trainer/*.yaml``)."""

    generations: int = setting(integer(1))
    envs: int = setting(integer(1, 65536))
    exploring_starts: bool = setting(BOOLEAN)
    eval_every: int = setting(integer(1))
    eval_episodes: int = setting(integer(1, 65536))
    eval_seed: int = setting(SEED)
    validation_seed: int = setting(SEED)
    checkpoint_every: int = setting(integer(1))
    progress: bool = setting(BOOLEAN)
    references: list[str] = setting(names(*REFERENCE_METHODS))


@dataclass
class ReplayTrainerSettings(TrainerSettings):
    """``trainer.*`` of the learners with a replay buffer: its size, the updates and their batches,
    and the exploration schedule (the schema of ``conf/trainer/default.yaml``, which every trainer
    YAML extends; the other learners leave these keys unread)."""

    updates_per_generation: int = setting(integer(0))
    batch_size: int = setting(integer(1))
    replay_capacity: int = setting(integer(1))
    learning_starts: int = setting(integer(0))
    explore_fraction: float = setting(number(0, 1))


@dataclass
class TopSettings:
    """The top-level keys with a range (``conf/config.yaml``)."""

    seed: int = setting(SEED)
    threads: int | None = setting(nullable(integer(1, 1024)))
    portable: bool = setting(BOOLEAN)


@dataclass
class LoggerSettings:
    """``logger.*``: the TorchRL logger of a run's metrics (``conf/logger/*.yaml``; ``mode`` W&B's alone)."""

    backend: str
    project: str
    mode: str | None = None


@dataclass
class HeldOutSettings:
    """``test.*``: an experiment's held-out test set (`ris_torchrl.scenarios.test_set`)."""

    layouts: int = setting(integer(0, 10**4))
    first_layout: int = setting(SEED)
    scenarios: list[str] = setting(names(*SCENARIO_NAMES))
    shifted: list[str] | None = setting(nullable(names(*SHIFTED_SETS)))  # null or absent: none

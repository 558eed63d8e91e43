"""Scenarios named on the command line: a run's config with ``ris-eval``'s overrides on top, and
the held-out test set of an experiment (``test:`` in its config), each scenario as overrides of
the run's config (evaluated at a run's end: `ris_torchrl.run_files.evaluate_test_set`).

Test layouts are fixed layouts (``env.layout_seed`` from ``test.first_layout``) that no training
stream draws and no selection sees: training draws its layouts from the env's generator (seeded by
the run's seed), the returned policy is chosen on the layouts of ``trainer.validation_seed``, and
the run's own evaluation uses those of ``trainer.eval_seed``. Choose settings on those; the test
set only reports.
"""

from __future__ import annotations

import dataclasses
import random

from omegaconf import DictConfig, OmegaConf

from .conf import SCENARIO_NAMES, SCENARIOS
from .envs import SystemConfig

EVAL_SETTINGS = ("trainer.eval_seed", "trainer.eval_episodes")  # besides env.* and scenario=
TEST_NAME = "test.json"  # a run's results on its experiment's test set
# a test scenario is one fixed layout of uniform devices, and fixed RISs, whatever the run
# trained on (a run trained with env.layout=clustered, mixed or varied is tested on the same layouts)
FIXED_LAYOUT = ["env.resample_layout=false", "env.resample_ris=false", "env.layout=uniform"]


def with_overrides(cfg: DictConfig, overrides: list[str]) -> DictConfig:
    """``cfg`` with ``overrides`` merged in the order given: ``scenario=<name>`` (or
    ``+scenario=``) merges ``conf/scenario/<name>.yaml``; ``env.<field>=``, ``trainer.eval_seed=``
    and ``trainer.eval_episodes=`` set one value; ``ValueError`` (one line) for anything else."""
    cfg = cfg.copy()
    OmegaConf.set_struct(cfg, False)  # a scenario file may add its own ``scenario`` section
    fields = {field.name for field in dataclasses.fields(SystemConfig)}
    for override in overrides:
        key, equals, value = override.lstrip("+").partition("=")
        if not equals:
            raise ValueError(f"override {override!r} is invalid: allowed key=value")
        if key == "scenario":
            if value not in SCENARIO_NAMES:
                raise ValueError(f"scenario={value!r} is invalid: allowed one of {', '.join(SCENARIO_NAMES)}")
            cfg = OmegaConf.merge(cfg, OmegaConf.load(SCENARIOS / f"{value}.yaml"))
        elif (key.startswith("env.") and key[4:] in fields) or key in EVAL_SETTINGS:
            cfg = OmegaConf.merge(cfg, OmegaConf.from_dotlist([f"{key}={value}"]))
        else:
            raise ValueError(
                f"override {key!r} is invalid: allowed env.<SystemConfig field>, "
                f"{', '.join(EVAL_SETTINGS)} or scenario=<name>"
            )
    return cfg


def held_out_layouts(cfg: DictConfig) -> dict[str, list[str]]:
    """The held-out layouts of ``cfg.test`` by name, as overrides of the run's config:
    ``layouts`` fixed layouts ``layout<seed>`` (devices and RISs, `FIXED_LAYOUT`), seeds from
    ``first_layout``."""
    test = cfg.get("test")
    if not test:
        return {}
    seeds = range(test.first_layout, test.first_layout + test.layouts)
    return {f"layout{seed}": [*FIXED_LAYOUT, f"env.layout_seed={seed}"] for seed in seeds}


def shifted_sets(cfg: DictConfig) -> dict[str, dict[str, list[str]]]:
    """The shifted test sets ``cfg.test.shifted`` names, each ``{instance: overrides of the run's
    config}`` with ``test.layouts`` fixed instances: ``ris_elsewhere<seed>``, the held-out layout
    of ``seed`` with its one RIS at a point drawn uniformly over the area (height kept) by
    Python's ``random.Random(seed + 3000)``; ``clustered<seed>`` and ``mixed<seed>``, the layouts
    of that kind (``env.layout``) of seeds ``first_layout + 1000 + i`` and ``first_layout + 2000 + i``."""
    test = cfg.get("test")
    if not test or not test.get("shifted"):
        return {}
    first, count, sets = test.first_layout, test.layouts, {}
    for name in test.shifted:
        instances = sets[name] = {}
        if name == "ris_elsewhere":
            height = cfg.env.ris_positions[0][2]
            for seed in range(first, first + count):
                draw = random.Random(seed + 3000)
                x, y = draw.uniform(0.0, cfg.env.x_max), draw.uniform(0.0, cfg.env.y_max)
                overrides = [f"env.layout_seed={seed}", f"env.ris_positions=[[{x:.1f},{y:.1f},{height}]]"]
                instances[f"ris_elsewhere{seed}"] = [*FIXED_LAYOUT, *overrides]
        else:
            start = first + (1000 if name == "clustered" else 2000)
            for seed in range(start, start + count):
                instances[f"{name}{seed}"] = [*FIXED_LAYOUT, f"env.layout={name}", f"env.layout_seed={seed}"]
    return sets


def test_set(cfg: DictConfig) -> dict[str, list[str]]:
    """The test scenarios of ``cfg.test`` by name, as overrides of the run's config: the
    `held_out_layouts`, the ``scenarios`` of ``conf/scenario`` (each on its own fixed layout),
    then the `shifted_sets`; empty without a ``test`` section."""
    if not cfg.get("test"):
        return {}
    suite = {name: [*FIXED_LAYOUT, f"scenario={name}"] for name in cfg.test.scenarios}
    shifted = {name: overrides for instances in shifted_sets(cfg).values() for name, overrides in instances.items()}
    return {**held_out_layouts(cfg), **suite, **shifted}


def test_systems(cfg: DictConfig) -> dict[str, SystemConfig]:
    """The system of each scenario of `test_set`, by name (``ValueError`` where one does not fit)."""
    scenarios = test_set(cfg).items()
    return {name: SystemConfig.from_config(with_overrides(cfg, overrides).env) for name, overrides in scenarios}


HELD_OUT, SUITE = "held-out layouts", "suite"  # the parts of a test set besides the shifted sets


def test_parts(cfg: DictConfig) -> dict[str, str]:
    """Each test scenario's part of the test set: `HELD_OUT`, `SUITE`, or its shifted set's name."""
    shifted = {name: part for part, instances in shifted_sets(cfg).items() for name in instances}
    held_out = held_out_layouts(cfg)
    return {name: HELD_OUT if name in held_out else shifted.get(name, SUITE) for name in test_set(cfg)}

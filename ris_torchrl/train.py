"""``ris-train``: train one method on the RIS-UAV system from its config (the class named by
``algo.method``, inside the run harness), or evaluate a method that does not learn.

    ris-train algo=ipdqn                 # the paper's AO-IPDQN
    ris-train algo=pdqn trainer=smoke    # the whole pipeline in seconds

The run directory receives ``config.yaml``, ``metrics.csv`` (one row per generation),
``checkpoint.pt``, ``summary.json`` (final evaluation) and the plots ``convergence.png`` and
``trajectory.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import hydra
import matplotlib
import torch
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf, open_dict

from . import checkpoint, conf, portable
from .augmentation import SymmetricSettings
from .envs import SystemConfig
from .harness import TrainingDiverged, TrainingRun
from .hppo import HybridPPOSettings
from .loops.offpolicy_settings import OffPolicySettings
from .method import learns
from .policies.heuristics import GreedySettings
from .policies.rollout import RolloutSettings
from .run_files import SUMMARY_NAME, standing
from .schemas import MethodSettings, ReplayTrainerSettings
from .settings import run_settings, with_settings_added_since

# the schema group's dataclasses by name (conf.SCHEMAS, the names ris-train --help lists)
SCHEMA_CLASSES = {
    "greedy": GreedySettings,
    "method": MethodSettings,
    "offpolicy": OffPolicySettings,
    "ppo": HybridPPOSettings,
    "rollout": RolloutSettings,
    "symmetric": SymmetricSettings,
    "trainer": ReplayTrainerSettings,
}


def register_configs() -> None:
    """Register ``env: system`` (the `SystemConfig` dataclass) and the schema group (`SCHEMA_CLASSES`)
    in Hydra's ConfigStore, and the resolver of the help's methods (``conf.METHODS_RESOLVER``)."""
    store = ConfigStore.instance()
    group, name = conf.SYSTEM_SCHEMA
    store.store(group=group, name=name, node=SystemConfig)
    for name, node in SCHEMA_CLASSES.items():
        store.store(group="schema", name=name, node=node)
    OmegaConf.register_new_resolver(conf.METHODS_RESOLVER, conf.method_lines, replace=True)


register_configs()


def train(cfg: DictConfig, run_dir: str | Path) -> dict:
    """Train (or, for a method that does not learn, evaluate) ``cfg.algo`` and write the run
    directory; returns the summary. The config is typed here, once (`run_settings`): the method is
    the class ``algo.method`` names, built from its typed settings."""
    settings = run_settings(cfg)
    run, cls = TrainingRun(settings, run_dir), settings.method
    if not learns(cls):
        return run.evaluate_only(cls.from_config(settings.algo, settings.seed))
    return run.train(cls(settings.algo, settings.trainer, settings.system, settings.seed, settings.device))


def resolve_resume(cfg: DictConfig) -> tuple[DictConfig, Path]:
    """For ``resume=<run dir>``: the original run's config (with the other ``key=value``
    overrides on top, e.g. ``trainer.generations`` to extend a run) and directory; else the Hydra
    run dir. Config-group choices (``algo=``, ``trainer=``, ``+experiment=``) and ``hydra.*``
    keys stay the original run's."""
    if not cfg.resume:
        return cfg, Path(HydraConfig.get().runtime.output_dir)
    run_dir = checkpoint.find_checkpoint(cfg.resume).parent
    original = with_settings_added_since(checkpoint.load_config(run_dir))
    hydra_config = HydraConfig.get()
    groups = set(hydra_config.runtime.choices)

    def applies(override: str) -> bool:
        key = override.split("=", 1)[0].lstrip("+~")
        return key != "resume" and key not in groups and not key.startswith("hydra.")

    given = [o for o in hydra_config.overrides.task if applies(o)]
    # current defaults < the original run < the other overrides (e.g. trainer.generations=400);
    # the method's settings are the original run's alone (the default algo is another method)
    try:
        with open_dict(cfg):
            cfg.algo = original.algo
        merged = OmegaConf.merge(cfg, original, OmegaConf.from_dotlist(given))
    except Exception as error:  # a hand-edited config.yaml that no longer fits the schema
        raise checkpoint.RunFileError(
            f"{run_dir / checkpoint.CONFIG_NAME} does not fit ris-train's config ({checkpoint.error_line(error)})"
        ) from error
    merged.resume = str(run_dir)
    return merged, run_dir


def config_differences(cfg: DictConfig, stored: DictConfig) -> list[str]:
    """The dotted config paths (``resume`` aside) where ``cfg`` and a run's stored config differ."""

    def flat(config: DictConfig) -> dict:
        container = OmegaConf.to_container(config, resolve=True)
        return {k: v for k, v in flatten(container).items() if k != "resume"}

    mine, theirs = flat(cfg), flat(stored)
    return sorted(key for key in mine.keys() | theirs.keys() if mine.get(key) != theirs.get(key))


def flatten(tree: dict, prefix: str = "") -> dict:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (lists stay values)."""
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def continue_or_refuse(cfg: DictConfig, run_dir: Path, in_sweep: bool) -> tuple[DictConfig, dict | None]:
    """A directory that holds a run (its checkpoint or summary; what a run killed before its first
    checkpoint left is overwritten). A new run never writes over it; in a sweep (``-m``) a run of
    the same config continues instead, so that the same multirun command with the same
    ``hydra.sweep.dir`` continues a sweep: returns ``(cfg, summary)`` for a finished run (kept as it
    is), ``(cfg with resume=run_dir, None)`` for an interrupted one, ``(cfg, None)`` for a new one."""
    found = [name for name in (checkpoint.CHECKPOINT_NAME, SUMMARY_NAME) if (run_dir / name).exists()]
    if cfg.resume or not found:
        return cfg, None
    hint = f"resume={run_dir} continues it, or choose another hydra.run.dir"
    if in_sweep:
        differences = config_differences(cfg, with_settings_added_since(checkpoint.load_config(run_dir)))
        if not differences:
            if (run_dir / SUMMARY_NAME).exists():
                return cfg, json.loads((run_dir / SUMMARY_NAME).read_text())
            cfg = cfg.copy()
            cfg.resume = str(run_dir)
            return cfg, None
        shown = ", ".join(differences[:3]) + (", ..." if len(differences) > 3 else "")
        hint = f"its config.yaml differs from this job's in {shown}: choose another hydra.sweep.dir"
    raise checkpoint.RunFileError(f"{run_dir} already holds a run ({', '.join(found)}): {hint}")


EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_INTERRUPTED = 2, 3, 130
# True once Hydra has composed the config and called main (a plain dict: the joblib launcher
# pickles main by value, and a threading primitive would not pickle)
TASK = {"started": False}


@hydra.main(config_path="conf", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    """The ``ris-train`` Hydra app: train (or resume) one run, print its summary. Exit codes: 2
    bad input (a setting, a run file, a busy run directory), 3 training diverged, 130 Ctrl-C."""
    TASK["started"] = True
    matplotlib.use("Agg")  # files only, no display
    try:
        cfg, run_dir = resolve_resume(cfg)
        portable.check(cfg.portable)
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        in_sweep = HydraConfig.get().mode == RunMode.MULTIRUN
        with checkpoint.locked(run_dir):
            cfg, summary = continue_or_refuse(cfg, run_dir, in_sweep)
            if summary is None:
                summary = train(cfg, run_dir)
            else:
                print(f"finished already: {run_dir} (its summary.json is kept)")
    except ValueError as error:  # a bad setting or run file: say which, without a traceback
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    except TrainingDiverged as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_DIVERGED)
    except KeyboardInterrupt:
        sys.exit(EXIT_INTERRUPTED)
    print(json.dumps({k: summary[k] for k in ("algo", "aoi", "energy_per_slot", "upload_rate", "return")}, indent=2))
    print(standing(summary, run_dir))
    print(f"run directory: {run_dir}")


def cli() -> None:
    """The ``ris-train`` command: `main`, with exit code 2 also when Hydra cannot compose the
    configuration (an unknown key, a value of the wrong type; Hydra's message says which)."""
    try:
        main()
    except SystemExit as stop:
        if stop.code == 1 and not TASK["started"]:
            sys.exit(EXIT_BAD_INPUT)
        raise


if __name__ == "__main__":
    cli()

"""A trained run's returned policy read back from its directory: for ``ris-eval``, for a planner
that builds on it (``algo=rollout algo.base=<run dir>``) and for a user's own scripts."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig

from . import checkpoint
from .envs import RISUAVEnv, SystemConfig
from .method import method_class
from .settings import with_settings_added_since


def check_runs_on(n_devices: int, trained: DictConfig) -> None:
    """``ValueError`` (one line) where the policy of the run of config ``trained`` cannot run with
    ``n_devices`` devices: networks over the flat observation have input and output sizes fixed by
    the device count they were trained with."""
    algo = trained.algo
    cls = method_class(algo)
    if n_devices != trained.env.n_devices and not cls.runs_on_any_device_count(algo):
        raise ValueError(
            f"env.n_devices={n_devices} is invalid for this {algo.name} policy: allowed "
            f"{trained.env.n_devices} (its networks' sizes are fixed by the device count it was trained with; "
            "algo.network=attention runs on any)"
        )


def trained_policy(state: dict, cfg: DictConfig) -> Callable:
    """``env -> policy``: the deterministic policy a run returned (its checkpoint ``state``, its
    config ``cfg``), built for each env it is given."""
    system = SystemConfig.from_config(cfg.env)
    make_policy = method_class(cfg.algo).policy_factory(cfg.algo, RISUAVEnv(system, batch_size=(1,)))
    return make_policy(checkpoint.returned_params(state))


def saved_run(path: str | Path) -> tuple[dict, DictConfig, Path]:
    """The checkpoint state, the config and the directory of the run at ``path`` (its directory
    or its checkpoint file); ``RunFileError`` (one line) where there is none."""
    state = checkpoint.load(path)
    run_dir = checkpoint.find_checkpoint(path).parent
    return state, with_settings_added_since(checkpoint.load_config(run_dir)), run_dir

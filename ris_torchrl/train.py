"""``ris-train`` and ``ris-eval``: train one method on the RIS-UAV system from its config (the loop
named by ``algo.method``, inside a run harness), and evaluate a trained policy on any scenario.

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
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf, open_dict
from tensordict import TensorDict

from . import checkpoint, conf
from .cli import eval_parser
from .envs import RISUAVEnv, SystemConfig
from .evaluation import evaluate
from .harness import TrainingDiverged, TrainingRun
from .method import learns, method_class
from .run_files import REPORTED, SUMMARY_NAME, finish, read_levels, reference_levels
from .scenarios import with_overrides
from .settings import check_settings, with_settings_added_since

conf.register_configs()


def train(cfg: DictConfig, run_dir: str | Path) -> dict:
    """Train (or, for a method that does not learn, evaluate) ``cfg.algo`` and write the run
    directory; returns the summary. The method is the class ``algo.method`` names."""
    run = TrainingRun(cfg, run_dir)
    cls = method_class(cfg.algo)
    if learns(cls):
        return run.train(cls(run))
    return run.evaluate_only(cls.from_config(cfg.algo, cfg.seed))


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


def standing(summary: dict, run_dir: Path) -> str:
    """The run's evaluation beside the reference levels of its scenario (references.json), one line each."""
    levels = read_levels(run_dir)
    lines = [f"{'':<10} {'AoI':>8} {'energy per slot (J)':>20} {'return':>10}"]
    for name, values in {"this run": summary, **{conf.method_label(k): v for k, v in levels.items()}}.items():
        lines.append(f"{name:<10} {values['aoi']:>8.2f} {values['energy_per_slot']:>20.1f} {values['return']:>10.1f}")
    return "\n".join(lines)


def cli() -> None:
    """The ``ris-train`` command: `main`, with exit code 2 also when Hydra cannot compose the
    configuration (an unknown key, a value of the wrong type; Hydra's message says which)."""
    try:
        main()
    except SystemExit as stop:
        if stop.code == 1 and not TASK["started"]:
            sys.exit(EXIT_BAD_INPUT)
        raise


def check_runs_on(cfg: DictConfig, trained: DictConfig) -> None:
    """``ValueError`` (one line) where a policy cannot run on ``cfg``'s scenario: networks over
    the flat observation have input and output sizes fixed by the device count they were trained with."""
    algo = trained.algo
    cls = method_class(algo)
    any_count = getattr(cls, "runs_on_any_device_count", lambda algo: False)(algo)
    if cfg.env.n_devices != trained.env.n_devices and not any_count:
        raise ValueError(
            f"env.n_devices={cfg.env.n_devices} is invalid for this {algo.name} policy: allowed "
            f"{trained.env.n_devices} (its networks' sizes are fixed by the device count it was trained with; "
            "algo.network=attention runs on any)"
        )


def trained_policy(state: dict, cfg: DictConfig):
    """``env -> policy``: the deterministic policy a run returned (its checkpoint ``state``, its
    config ``cfg``), built for each env it is given."""
    system = SystemConfig.from_config(cfg.env)
    make_policy = method_class(cfg.algo).policy_factory(cfg.algo, RISUAVEnv(system, batch_size=(1,)))
    return make_policy({name: TensorDict(state[f"best_{name}"], batch_size=[]) for name in ("actor", "critic")})


def eval_main(argv: list[str] | None = None) -> None:
    """``ris-eval <run dir or checkpoint> [key=value ...]``: evaluate a trained policy with the
    run's protocol, on its own scenario or on another one, beside Greedy and Random on that scenario."""
    args = eval_parser().parse_args(argv)
    matplotlib.use("Agg")  # files only, no display
    try:
        state = checkpoint.load(args.path)
        run_dir = checkpoint.find_checkpoint(args.path).parent
        trained = with_settings_added_since(checkpoint.load_config(run_dir))
        cfg = with_overrides(trained, args.overrides)
        if args.episodes is not None:
            cfg.trainer.eval_episodes = args.episodes
        check_settings(cfg)
        system = SystemConfig.from_config(cfg.env)
        check_runs_on(cfg, trained)
        policy = trained_policy(state, cfg)
        policy(RISUAVEnv(system, batch_size=(1,)))  # the checkpoint's parameters fit the networks
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    algo, trainer = cfg.algo, cfg.trainer
    summary, rollout, eval_env = evaluate(policy, system, trainer.eval_episodes, trainer.eval_seed)
    # the references' levels on these episodes: the run's own, or computed anew for other ones
    same_episodes = not args.overrides and args.episodes is None
    levels = read_levels(run_dir) if same_episodes else reference_levels(cfg)
    if args.overrides:  # another scenario: the training curve is not this scenario's
        out = args.out or run_dir / "eval" / ",".join(args.overrides).replace("/", "_")
        history = [{"generation": 0, **{f"eval_{k}": summary[k] for k in REPORTED}}]
    else:
        out, history = args.out or run_dir / "eval", state["history"]
    summary = finish(out, algo.name, summary, rollout, eval_env, history, levels)
    print(json.dumps({k: summary[k] for k in ("algo", "aoi", "energy_per_slot", "upload_rate", "return")}, indent=2))
    print(standing(summary, out))
    print(f"evaluation directory: {out}")


if __name__ == "__main__":
    cli()

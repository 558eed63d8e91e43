"""``ris-eval``: a trained policy again, with its run's protocol, on the run's own scenario or on
another one, beside Greedy and Random on that scenario (`main`, from the arguments
`ris_torchrl.cli.eval_parser` parsed)."""

from __future__ import annotations

import argparse
import json
import sys

import matplotlib

from .envs import RISUAVEnv, SystemConfig
from .evaluation import evaluate
from .run_files import REPORTED, finish, read_levels, reference_levels, standing
from .saved_runs import check_runs_on, saved_run, trained_policy
from .scenarios import with_overrides
from .schemas import TrainerSettings
from .settings import check_settings, typed
from .train import EXIT_BAD_INPUT  # a bad override, or a policy that cannot run there


def main(args: argparse.Namespace) -> None:
    """Evaluate the policy of ``args.path`` on the scenario of ``args.overrides`` (the run's own
    without any), write the evaluation directory and print the result beside the references."""
    matplotlib.use("Agg")  # files only, no display
    try:
        state, trained, run_dir = saved_run(args.path)
        cfg = with_overrides(trained, args.overrides)
        if args.episodes is not None:
            cfg.trainer.eval_episodes = args.episodes
        check_settings(cfg)
        system = SystemConfig.from_config(cfg.env)
        trainer = typed(TrainerSettings, cfg.trainer, "trainer", strict=False)
        check_runs_on(cfg.env.n_devices, trained)
        policy = trained_policy(state, cfg)
        policy(RISUAVEnv(system, batch_size=(1,)))  # the checkpoint's parameters fit the networks
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    summary, rollout, eval_env = evaluate(policy, system, trainer.eval_episodes, trainer.eval_seed)
    # the references' levels on these episodes: the run's own, or computed anew for other ones
    same_episodes = not args.overrides and args.episodes is None
    levels = read_levels(run_dir) if same_episodes else reference_levels(system, trainer, cfg.seed, cfg.device)
    if args.overrides:  # another scenario: the training curve is not this scenario's
        out = args.out or run_dir / "eval" / ",".join(args.overrides).replace("/", "_")
        history = [{"generation": 0, **{f"eval_{k}": summary[k] for k in REPORTED}}]
    else:
        out, history = args.out or run_dir / "eval", state["history"]
    summary = finish(out, cfg.algo.name, summary, rollout, eval_env, history, levels)
    print(json.dumps({k: summary[k] for k in ("algo", "aoi", "energy_per_slot", "upload_rate", "return")}, indent=2))
    print(standing(summary, out))
    print(f"evaluation directory: {out}")

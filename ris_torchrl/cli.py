"""The entry points of ``ris-train`` and ``ris-eval``, light to import: ``--help`` answers at once
(the help of ``ris-train`` is the template of conf/config.yaml, as Hydra would print it), and the
commands load torch only to run."""

from __future__ import annotations

import argparse
import sys
from importlib import resources
from pathlib import Path

import yaml

from . import portable
from .conf import METHODS_RESOLVER, SCHEMAS, SYSTEM_SCHEMA, method_lines


def config_groups() -> str:
    """Hydra's listing of the config groups, ``group: option, ...`` one per line: the YAML files
    under conf/ (a group per folder, ``experiment/smoke`` nested), the structured ``env`` config
    and the ``schema`` group."""
    groups: dict[str, list[str]] = {}

    def walk(folder, prefix: str) -> None:
        for child in folder.iterdir():
            if child.is_dir() and child.name != "__pycache__":
                walk(child, f"{prefix}{child.name}/")
            elif prefix and child.name.endswith(".yaml"):
                groups.setdefault(prefix.rstrip("/"), []).append(child.name.removesuffix(".yaml"))

    walk(resources.files("ris_torchrl") / "conf", "")
    group, name = SYSTEM_SCHEMA
    groups.setdefault(group, []).append(name)
    groups.setdefault("schema", []).extend(SCHEMAS)
    return "".join(f"{group}: {', '.join(sorted(names))}\n" for group, names in sorted(groups.items()))


def train_help() -> str:
    """The help of ``ris-train``: conf/config.yaml's ``hydra.help.template`` with its groups and methods."""
    config = yaml.safe_load((resources.files("ris_torchrl") / "conf" / "config.yaml").read_text())
    template = config["hydra"]["help"]["template"]
    return template.replace("$APP_CONFIG_GROUPS", config_groups()).replace(f"${{{METHODS_RESOLVER}:}}", method_lines())


def ris_train() -> None:
    """``ris-train [overrides]``: `ris_torchrl.train.cli`; ``-h``/``--help`` prints `train_help`."""
    if any(arg in ("-h", "--help") for arg in sys.argv[1:]):
        print(train_help())
        return
    if portable.asked(sys.argv[1:]):
        portable.pin()  # before torch loads, here and in the sweep's worker processes
    from .train import cli

    cli()


def eval_parser() -> argparse.ArgumentParser:
    """The arguments of ``ris-eval``."""
    parser = argparse.ArgumentParser(
        prog="ris-eval",
        description="Evaluate a trained policy with its run's protocol, on the run's scenario or another one, "
        "beside Greedy and Random on that scenario.",
        epilog="examples:\n"
        "  ris-eval runs/generalist/<date>_<time>                     the run's own scenario\n"
        "  ris-eval RUN env.resample_layout=false env.layout_seed=3   one fixed layout (and env.resample_ris=false\n"
        "                                                             for a run trained with resample_ris)\n"
        "  ris-eval RUN env.n_devices=15 scenario=two_ris             15 devices, two RISs\n"
        "writes summary.json (and references.json, trajectory.png, convergence.png) into RUN/eval, or\n"
        "RUN/eval/<overrides> for another scenario (or --out). Exit code 2: a bad override, or a policy\n"
        "that cannot run there (an MLP on another device count).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("path", help="a run directory or its checkpoint.pt")
    parser.add_argument(
        "overrides", nargs="*", help="env.<field>=<value>, scenario=<name>, trainer.eval_seed=, trainer.eval_episodes="
    )
    parser.add_argument("--episodes", type=int, default=None, help="evaluation episodes (default: the run's)")
    parser.add_argument("--out", type=Path, default=None, help="where to write (default: RUN/eval[/<overrides>])")
    return parser


def ris_eval(argv: list[str] | None = None) -> None:
    """``ris-eval``: its arguments parsed once (``--help`` without torch), then `ris_torchrl.trained.main`."""
    args = eval_parser().parse_args(argv)
    from .trained import main

    main(args)

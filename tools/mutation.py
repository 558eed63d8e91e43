"""Mutation testing of the modules whose bugs would change every number: each mutant is one small
change of the source (an operator, a comparison, a constant, a sign), and the fast tests that
cover the module either fail on it (killed) or do not (survived: a missing test, or a change that
cannot alter behaviour). The library's own copy is never touched: the mutants run in a copy of
the repository (``git ls-files``) in a temporary directory.

    python tools/mutation.py                              # every module below, 12 mutants each
    python tools/mutation.py --modules ris_torchrl/evaluation.py --mutants 30
    python tools/mutation.py --out mutation.json          # the mutants and their fate as JSON

Mutants are drawn with a fixed seed from every eligible site of the module's AST, so a run is
repeatable; ``--mutants 0`` takes every site. One pytest process per mutant (``-x``, one torch
thread); a mutant whose tests run past ``--timeout`` (default: ten times the unmutated run)
counts as killed (it hangs).
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# module -> the fast tests that cover it
TARGETS = {
    "ris_torchrl/envs/ris_uav.py": ["test_env.py", "test_gains.py", "test_properties.py", "test_phases.py"],
    "ris_torchrl/envs/channels.py": ["test_channels.py", "test_gains.py", "test_env.py"],
    "ris_torchrl/evaluation.py": ["test_evaluation.py"],
    "ris_torchrl/learner.py": ["test_learner.py", "test_losses.py"],
    "ris_torchrl/collectors/ga.py": ["test_ga.py", "test_collector.py"],
    "ris_torchrl/collectors/population.py": ["test_ga.py", "test_collector.py"],
    "ris_torchrl/collectors/evolutionary.py": ["test_collector.py", "test_ga.py"],
    "ris_torchrl/policies/heuristics.py": ["test_heuristics.py", "test_baselines.py"],
    "ris_torchrl/policies/candidates.py": ["test_heuristics.py", "test_attention.py"],
    "ris_torchrl/policies/index.py": ["test_index_policies.py"],
    "ris_torchrl/augmentation.py": ["test_augmentation.py"],
    "ris_torchrl/policies/rollout.py": ["test_rollout.py", "test_rollout_planner.py"],
    "ris_torchrl/scenarios.py": ["test_scenarios.py"],
    "ris_torchrl/run_files.py": ["test_run_files.py"],
}
SWAPS = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.FloorDiv: ast.Mult,
    ast.Mod: ast.FloorDiv,
    ast.Pow: ast.Mult,
    ast.Lt: ast.GtE,
    ast.LtE: ast.Gt,
    ast.Gt: ast.LtE,
    ast.GtE: ast.Lt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
    ast.And: ast.Or,
    ast.Or: ast.And,
    ast.Is: ast.IsNot,
    ast.IsNot: ast.Is,
    ast.In: ast.NotIn,
    ast.NotIn: ast.In,
}


@dataclass
class Mutant:
    module: str
    line: int
    change: str
    fate: str = ""  # killed | survived | timeout
    seconds: float = 0.0


def docstring_nodes(tree: ast.AST) -> set[int]:
    """The ids of the docstring constants (never mutated)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                found.add(id(first.value))
    return found


def sites(tree: ast.AST) -> list[tuple[ast.AST, str]]:
    """Every mutable site: (node, kind), in a fixed order."""
    skip = docstring_nodes(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.BinOp, ast.BoolOp)) and type(node.op) in SWAPS:
            found.append((node, "op"))
        elif isinstance(node, ast.Compare) and type(node.ops[0]) in SWAPS:
            found.append((node, "compare"))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.Not)):
            found.append((node, "unary"))
        elif isinstance(node, ast.Constant) and id(node) not in skip:
            if isinstance(node.value, (bool, int, float)):  # numbers and flags, not strings or None
                found.append((node, "constant"))
    return found


def mutate(source: str, index: int) -> tuple[str, int, str]:
    """The source with site ``index`` changed, its line and the change in words."""
    tree = ast.parse(source)
    node, kind = sites(tree)[index]
    before = ast.get_source_segment(source, node) or ast.unparse(node)
    if kind == "op":
        node.op = SWAPS[type(node.op)]()
    elif kind == "compare":
        node.ops[0] = SWAPS[type(node.ops[0])]()
    elif kind == "constant":
        value = node.value
        if isinstance(value, bool):
            node.value = not value
        else:
            node.value = value + 1 if isinstance(value, int) else value * 2 + 1
    replacement = node.operand if kind == "unary" else node
    after = ast.unparse(replacement)
    if kind == "unary":  # drop the minus or the not
        parent = next(p for p in ast.walk(tree) for child in ast.iter_child_nodes(p) if child is node)
        for field, value in ast.iter_fields(parent):
            if value is node:
                setattr(parent, field, node.operand)
            elif isinstance(value, list):
                setattr(parent, field, [node.operand if item is node else item for item in value])
    line = source.splitlines()[node.lineno - 1]
    if node.end_lineno == node.lineno and kind in ("constant", "unary"):  # show it in its line
        change = f"{line[: node.col_offset].lstrip()}[{before} -> {after}]{line[node.end_col_offset :]}"
        return ast.unparse(tree), node.lineno, short(change, 110)
    return ast.unparse(tree), node.lineno, f"{short(before)}  ->  {short(after)}"


def short(code: str, width: int = 70) -> str:
    """One line of at most ``width`` characters."""
    code = " ".join(code.split())
    return code if len(code) <= width else code[: width - 3] + "..."


def run_tests(copy: Path, tests: list[str], timeout: float) -> tuple[str, float]:
    """``killed`` (a test failed), ``survived`` or ``timeout``, and the seconds taken."""
    env = {**os.environ, "PYTHONPATH": str(copy), "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-m", "not e2e", "-p", "no:cacheprovider"]
    start = time.monotonic()
    try:
        result = subprocess.run(
            [*command, *[f"tests/{t}" for t in tests]], cwd=copy, env=env, capture_output=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return "timeout", time.monotonic() - start
    return ("survived" if result.returncode == 0 else "killed"), time.monotonic() - start


def copy_repository(target: Path) -> None:
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (ROOT / name).is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, target / name)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modules", nargs="+", default=list(TARGETS), help="modules (paths as in TARGETS)")
    parser.add_argument("--mutants", type=int, default=12, help="mutants per module (0: every site)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="seconds per mutant's tests (default: 10 x the unmutated run, >= 60)",
    )
    parser.add_argument("--out", type=Path, default=None, help="write the mutants and their fate as JSON")
    args = parser.parse_args(argv)
    unknown = [m for m in args.modules if m not in TARGETS]
    if unknown:
        parser.error(f"--modules: {', '.join(unknown)} not among {', '.join(TARGETS)}")
    results: list[Mutant] = []
    with tempfile.TemporaryDirectory(prefix="ris-mutation-") as directory:
        copy = Path(directory)
        copy_repository(copy)
        for module in args.modules:
            original = (copy / module).read_text()
            fate, seconds = run_tests(copy, TARGETS[module], args.timeout or 3600.0)
            if fate != "survived":
                sys.exit(f"{module}: its tests fail before any mutation ({fate})")
            timeout = args.timeout or max(60.0, 10 * seconds)  # past it a mutant hangs: killed
            count = len(sites(ast.parse(original)))
            chosen = sorted(random.Random(args.seed).sample(range(count), min(args.mutants or count, count)))
            print(f"{module}: {len(chosen)} of {count} sites; tests {seconds:.0f} s unmutated", flush=True)
            try:
                for index in chosen:
                    source, line, change = mutate(original, index)
                    (copy / module).write_text(source)
                    fate, seconds = run_tests(copy, TARGETS[module], timeout)
                    results.append(Mutant(module, line, change, fate, round(seconds, 1)))
                    print(f"  {fate:<8} line {line}: {change}", flush=True)
            finally:
                (copy / module).write_text(original)
    print("\n| module | mutants | killed | kill rate |\n| --- | --- | --- | --- |")
    for module in args.modules:
        mine = [m for m in results if m.module == module]
        killed = sum(m.fate != "survived" for m in mine)
        print(f"| `{module}` | {len(mine)} | {killed} | {killed / max(len(mine), 1):.0%} |")
    if args.out:
        args.out.write_text(json.dumps([asdict(m) for m in results], indent=2))


if __name__ == "__main__":
    main()

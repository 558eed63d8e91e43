"""The ``ris-train`` / ``ris-eval`` command lines, run as subprocesses in a temporary directory.

A run pays about 7 s of CPU for its imports, a large part of each smoke run on a 2-core machine.
So the module starts all the runs that its selected tests need at once, a few processes at a
time with one thread each, and each test waits for its own; the interrupt-then-resume run and
the evaluation of a finished run are chains in background threads. The nine algorithms run as
two Hydra sweeps (``ris-train -m algo=a,b,...``, run directories ``<tmp>/<algo>``, one import
per sweep); the resume, evaluation, logger and bad-input checks are single runs.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

BIN = Path(sys.executable).parent
RIS_TRAIN, RIS_EVAL = BIN / "ris-train", BIN / "ris-eval"
LEARNERS = ["ipdqn", "gapdqn", "pdqn", "mpdqn", "pddpg", "ipdqn_no_eh", "dqn"]
HEURISTICS = ["random", "fixed", "greedy"]
ALGOS = LEARNERS + HEURISTICS
POPULATION = {"ipdqn", "gapdqn", "mpdqn", "ipdqn_no_eh"}  # the methods with a GA population
SMOKE = ["trainer=smoke", "trainer.progress=false"]
RESUME_RUN = ["algo=ipdqn", *SMOKE, "trainer.generations=4", "seed=3"]
EXTENDED = 7  # generations of the reference run resumed with a larger budget
TIMEOUT = 420  # seconds for one command on a busy 2-core machine
CONCURRENT = 5  # subprocesses at once
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
ENV.pop("HYDRA_FULL_ERROR", None)
TENSORBOARD = importlib.util.find_spec("tensorboard") is not None
SMOKE_CFG = OmegaConf.load(
    Path(importlib.util.find_spec("ris_torchrl").origin).parent / "conf" / "trainer" / "smoke.yaml"
)
GENERATIONS, EVAL_EVERY = SMOKE_CFG.trainer.generations, SMOKE_CFG.trainer.eval_every
SUMMARY_KEYS = [f"{name}{suffix}" for name in ("aoi", "energy_per_slot", "upload_rate") for suffix in ("", "_std")]

pytestmark = [
    pytest.mark.e2e,
    pytest.mark.skipif(not RIS_TRAIN.exists(), reason=f"no ris-train next to {sys.executable}"),
]


class Runs:
    """The command-line runs of this module, started in the background and awaited by name."""

    def __init__(self, root: Path):
        self.root = root
        self.slots = threading.Semaphore(CONCURRENT)
        self.pool = ThreadPoolExecutor(max_workers=32)
        self.futures, self.lock = {}, threading.Lock()
        self.processes: set[subprocess.Popen] = set()
        self.sweep_of: dict[str, str] = {}  # algorithm -> the sweep job that runs it

    # --- jobs ---------------------------------------------------------------------------------
    def job(self, name: str):
        """The function computing the job ``name``."""
        kind, _, arg = name.partition(":")
        if kind == "sweep":  # the algorithms ``arg`` (comma-separated) in one process
            return lambda: self.run(
                [
                    RIS_TRAIN,
                    "-m",
                    f"algo={arg}",
                    *SMOKE,
                    f"hydra.sweep.dir={self.root}",
                    "hydra.sweep.subdir=${algo.name}",
                ]
            )
        if kind == "eval":  # ris-eval of the finished run ``arg`` (a job name)
            return lambda: (self.get(arg), self.run([RIS_EVAL, self.root / arg]))[1]
        if kind == "extend":  # a copy of the finished run ``arg``, resumed with a larger budget
            return lambda: self.extended(arg)
        return {
            "reference": lambda: self.run([RIS_TRAIN, *RESUME_RUN, f"hydra.run.dir={self.root / 'reference'}"]),
            "interrupted": self.interrupted_then_resumed,
            "bad_e_max": lambda: self.run(
                [RIS_TRAIN, "algo=pdqn", *SMOKE, "env.e_max=-1", f"hydra.run.dir={self.root / 'bad_e_max'}"]
            ),
            "unknown_algo": lambda: self.run(
                [RIS_TRAIN, "algo=no_such_algo", *SMOKE, f"hydra.run.dir={self.root / 'unknown_algo'}"]
            ),
            "tensorboard": lambda: self.run(
                [RIS_TRAIN, "algo=pdqn", *SMOKE, "logger=tensorboard", f"hydra.run.dir={self.root / 'tensorboard'}"]
            ),
        }[name]

    def submit(self, name: str):
        with self.lock:
            if name not in self.futures:
                self.futures[name] = self.pool.submit(self.job(name))
            return self.futures[name]

    def get(self, name: str):
        return self.submit(name).result(timeout=3 * TIMEOUT)

    def train(self, algo: str) -> subprocess.CompletedProcess:
        """The finished sweep that trained ``algo`` (a sweep of its own if none was planned)."""
        return self.get(self.sweep_of.get(algo, f"sweep:{algo}"))

    def close(self):
        for process in list(self.processes):
            if process.poll() is None:
                process.kill()
        self.pool.shutdown(wait=True, cancel_futures=True)

    # --- processes -------------------------------------------------------------------------------
    def start(self, args) -> subprocess.Popen:
        process = subprocess.Popen(
            [str(a) for a in args], cwd=self.root, env=ENV, text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        self.processes.add(process)
        return process

    def run(self, args) -> subprocess.CompletedProcess:
        with self.slots:
            process = self.start(args)
            try:
                out, err = process.communicate(timeout=TIMEOUT)
            finally:
                if process.poll() is None:
                    process.kill()
                    process.communicate()
        return subprocess.CompletedProcess(process.args, process.returncode, out, err)

    def interrupted_then_resumed(self) -> dict:
        """The resume run: SIGINT once its first generation is in metrics.csv, then ``resume=``."""
        run_dir = self.root / "interrupted"
        with self.slots:
            process = self.start([RIS_TRAIN, *RESUME_RUN, f"hydra.run.dir={run_dir}"])
            try:
                deadline = time.monotonic() + TIMEOUT
                while not (run_dir / "metrics.csv").exists() and process.poll() is None:
                    assert time.monotonic() < deadline, "no generation finished in time"
                    time.sleep(0.02)
                process.send_signal(signal.SIGINT)
                out, err = process.communicate(timeout=TIMEOUT)
            finally:
                if process.poll() is None:
                    process.kill()
                    process.communicate()
        interrupted = subprocess.CompletedProcess(process.args, process.returncode, out, err)
        assert (run_dir / "metrics.csv").exists(), f"exit {process.returncode} before generation 1\n{err[-3000:]}"
        assert (run_dir / "checkpoint.pt").exists(), (
            f"no checkpoint after SIGINT, exit {process.returncode}\n{err[-3000:]}"
        )
        result = dict(
            run_dir=run_dir, interrupted=interrupted, rows=read_metrics(run_dir), checkpoint=load_checkpoint(run_dir)
        )
        result["resumed"] = self.run([RIS_TRAIN, f"resume={run_dir}", "trainer.progress=false"])
        return result

    def extended(self, name: str) -> subprocess.CompletedProcess:
        """The finished run ``name`` copied to ``extended``, resumed to EXTENDED generations."""
        self.get(name)
        shutil.copytree(self.root / name, self.root / "extended")
        return self.run([RIS_TRAIN, f"resume={self.root / 'extended'}", f"trainer.generations={EXTENDED}", *SMOKE[1:]])


# which runs each test needs, started together when the module's first test asks for them
NEEDS = {
    "test_every_algo_writes_its_run_directory": lambda params: [f"train:{params['algo']}"],  # see runs()
    "test_resume_after_sigint_is_exact": lambda params: ["interrupted", "reference"],
    "test_invalid_override_names_the_field": lambda params: ["bad_e_max"],
    "test_unknown_algo_fails": lambda params: ["unknown_algo"],
    "test_ris_eval_writes_eval_summary": lambda params: ["eval:reference"],
    "test_resume_with_a_larger_budget_extends_the_run": lambda params: ["extend:reference"],
    "test_tensorboard_logger": lambda params: ["tensorboard"] if TENSORBOARD else [],
}
ORDER = ["interrupted", "reference", "eval:reference", "extend:reference"]  # the chains first


@pytest.fixture(scope="module")
def runs(request, tmp_path_factory):
    runs = Runs(tmp_path_factory.mktemp("cli"))
    needed = []
    for item in request.session.items:
        if item.module is request.module and item.originalname in NEEDS:
            params = getattr(getattr(item, "callspec", None), "params", {})
            needed += [name for name in NEEDS[item.originalname](params) if name not in needed]
    # the selected algorithms in two sweeps of similar cost: the population methods, the others
    algos = [name.partition(":")[2] for name in needed if name.startswith("train:")]
    for group in ([a for a in algos if a in POPULATION], [a for a in algos if a not in POPULATION]):
        if group:
            sweep = "sweep:" + ",".join(group)
            runs.sweep_of.update(dict.fromkeys(group, sweep))
            runs.submit(sweep)
    needed = [name for name in needed if not name.startswith("train:")]
    for name in sorted(needed, key=lambda n: ORDER.index(n) if n in ORDER else len(ORDER)):
        runs.submit(name)
    yield runs
    runs.close()


# --- helpers ------------------------------------------------------------------------------------------
def read_metrics(run_dir: Path) -> list[dict]:
    with (run_dir / "metrics.csv").open(newline="") as stream:
        return list(csv.DictReader(stream))


def load_checkpoint(run_dir: Path) -> dict:
    return torch.load(run_dir / "checkpoint.pt", weights_only=True)


def assert_ok(result: subprocess.CompletedProcess):
    assert result.returncode == 0, f"{result.args}\nexit {result.returncode}\n{result.stderr[-3000:]}"
    assert "Traceback" not in result.stderr, result.stderr[-3000:]


def assert_png(file: Path):
    data = file.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", file
    assert len(data) > 2000, file


def assert_summary(summary: dict, algo: str):
    assert summary["algo"] == algo
    for key in SUMMARY_KEYS:
        assert isinstance(summary[key], float) and math.isfinite(summary[key]), key
    assert summary["aoi"] >= 1.0  # an AoI is at least one slot
    assert summary["energy_per_slot"] > 0.0  # the UAV always spends propulsion energy
    assert 0.0 <= summary["upload_rate"] <= 1.0
    assert all(summary[f"{name}_std"] >= 0.0 for name in ("aoi", "energy_per_slot", "upload_rate"))


def number(text: str) -> float:
    return float(text) if text != "" else math.nan


def same_number(x: float, y: float) -> bool:
    return x == y or (math.isnan(x) and math.isnan(y))


def assert_tensors_equal(x, y, where=""):
    """Nested dicts / lists of tensors and plain values, compared exactly."""
    if isinstance(x, dict):
        assert set(x) == set(y), where
        for key in x:
            assert_tensors_equal(x[key], y[key], f"{where}/{key}")
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y), where
        for i, (a, b) in enumerate(zip(x, y)):
            assert_tensors_equal(a, b, f"{where}[{i}]")
    elif torch.is_tensor(x):
        assert torch.is_tensor(y) and x.dtype == y.dtype and torch.equal(x, y), where
    elif isinstance(x, float):
        assert same_number(x, y), where
    else:
        assert x == y, where


# --- every algorithm, end to end ----------------------------------------------------------------------
@pytest.mark.parametrize("algo", ALGOS)
def test_every_algo_writes_its_run_directory(runs, algo):
    result = runs.train(algo)
    run_dir = runs.root / algo
    learner = algo in LEARNERS
    # the sweep stops at a failing job: look for this algorithm's own output first
    assert (run_dir / "summary.json").exists(), f"{result.args}\nexit {result.returncode}\n{result.stderr[-3000:]}"
    assert f"run directory: {run_dir}\n" in result.stdout
    output = result.stdout[: result.stdout.index(f"run directory: {run_dir}\n")]
    start = output.rindex('{\n  "algo"')
    end = output.index("\n}\n", start) + 2
    printed = json.loads(output[start:end])  # the summary it prints, then the reference levels
    standing = output[end:].split("\n")
    assert standing[2].startswith("this run") and (algo not in LEARNERS or standing[3].startswith("Greedy"))

    summary = json.loads((run_dir / "summary.json").read_text())
    assert_summary(summary, algo)
    assert printed == {key: summary[key] for key in ("algo", "aoi", "energy_per_slot", "upload_rate", "return")}

    cfg = OmegaConf.load(run_dir / "config.yaml")  # the composed config, smoke trainer included
    assert cfg.algo.name == algo and cfg.trainer == OmegaConf.merge(cfg.trainer, SMOKE_CFG.trainer)
    assert cfg.trainer.progress is False and cfg.env.n_slots == SMOKE_CFG.env.n_slots
    assert cfg.env.harvesting is (algo != "ipdqn_no_eh")
    if algo in ("random", "fixed"):
        assert cfg.env.phase == algo

    rows = read_metrics(run_dir)
    header = list(rows[0])
    assert "generation" in header and "eval_aoi" in header
    if learner:
        # the run returns the actor of best validation return; its final evaluation is the row's
        # evaluation of the same actor (same deterministic protocol, same evaluation seed)
        evaluated = [row for row in rows if row["val_return"] != ""]
        chosen = max(evaluated, key=lambda row: number(row["val_return"]))
        assert int(chosen["generation"]) == summary["selected_generation"]
        assert number(chosen["eval_aoi"]) == pytest.approx(summary["aoi"], rel=1e-9)
    else:  # the last row's evaluation is the final one
        assert number(rows[-1]["eval_aoi"]) == pytest.approx(summary["aoi"], rel=1e-9)
    if learner:
        assert "train_return_max" in header and "train_return_mean" in header
        generations = list(range(1, GENERATIONS + 1))
        assert [int(row["generation"]) for row in rows] == generations
        fitness = [number(row["train_return_max"]) for row in rows]
        assert all(math.isfinite(f) for f in fitness)
        assert all(number(row["train_return_max"]) >= number(row["train_return_mean"]) for row in rows)
        # evaluations every trainer.eval_every generations and after the last one
        assert [row["eval_aoi"] != "" for row in rows] == [g % EVAL_EVERY == 0 or g == GENERATIONS for g in generations]
    else:
        assert [int(row["generation"]) for row in rows] == [0]

    assert_png(run_dir / "convergence.png")
    assert_png(run_dir / "trajectory.png")

    if learner:
        state = load_checkpoint(run_dir)  # the safe unpickler
        assert state["generation"] == GENERATIONS and len(state["history"]) == GENERATIONS
        assert {"agent", "best_actor", "collector", "env_generator", "global_rng"} <= set(state)
        networks = state["agent"]["learner"]["loss"]
        assert networks and all(torch.is_tensor(v) for v in networks.values())
        assert all(torch.isfinite(v).all() for v in networks.values() if v.is_floating_point())
        assert state["agent"]["learner"]["buffer"]["_storage"]
        last = number(rows[-1]["train_return_max"])
        assert state["history"][-1]["train_return_max"] == pytest.approx(last, rel=1e-12)
        if algo in POPULATION:
            assert cfg.algo.population >= 2
            assert state["collector"]["generation"] == GENERATIONS
            population = state["collector"]["population"]
            assert population["fitness"].shape == (cfg.algo.population + 1,)  # psi plus the RL actor
            assert population["fitness"].max().item() == pytest.approx(fitness[-1])
        else:
            assert cfg.algo.population == 0 and state["collector"] == {}
    else:
        assert not (run_dir / "checkpoint.pt").exists()


# --- Ctrl-C and resume ----------------------------------------------------------------------------------
def test_resume_after_sigint_is_exact(runs):
    reference = runs.get("reference")
    assert_ok(reference)
    result = runs.get("interrupted")

    # SIGINT: finish the current generation, write a checkpoint, exit 130
    interrupted = result["interrupted"]
    assert interrupted.returncode == 130, interrupted.stderr[-3000:]
    stopped = result["checkpoint"]["generation"]
    assert 1 <= stopped < 4
    assert len(result["rows"]) == stopped == len(result["checkpoint"]["history"])
    assert f"interrupted after generation {stopped}" in interrupted.stderr
    assert "resume=" in interrupted.stderr
    assert "Traceback" not in interrupted.stderr

    # resume=<run dir> continues to generation 4, landing exactly where the uninterrupted run did
    assert_ok(result["resumed"])
    run_dir = result["run_dir"]
    a, b = load_checkpoint(runs.root / "reference"), load_checkpoint(run_dir)
    assert a["generation"] == b["generation"] == 4
    loss_a, loss_b = a["agent"]["learner"]["loss"], b["agent"]["learner"]["loss"]
    assert list(loss_a) == list(loss_b) and loss_a
    for key in loss_a:
        assert torch.equal(loss_a[key], loss_b[key]), key
    assert_tensors_equal(a["collector"], b["collector"], "collector")
    assert_tensors_equal(a["best_actor"], b["best_actor"], "best_actor")
    assert torch.equal(a["env_generator"], b["env_generator"])
    assert torch.equal(a["global_rng"]["torch_cpu"], b["global_rng"]["torch_cpu"])
    assert torch.equal(a["global_rng"]["numpy"][1], b["global_rng"]["numpy"][1])

    rows_a, rows_b = read_metrics(runs.root / "reference"), read_metrics(run_dir)
    assert [row["generation"] for row in rows_b] == ["1", "2", "3", "4"]
    for row_a, row_b in zip(rows_a, rows_b, strict=True):
        for key in row_a:
            if not key.endswith("_s"):  # timings
                assert same_number(number(row_a[key]), number(row_b[key])), (row_a["generation"], key)
    summary_a = json.loads((runs.root / "reference" / "summary.json").read_text())
    summary_b = json.loads((run_dir / "summary.json").read_text())
    assert summary_a == summary_b


def test_resume_with_a_larger_budget_extends_the_run(runs):
    """resume=<run dir> trainer.generations=7 on a finished 4-generation run: it runs on, the
    replay buffer grows past the old budget's capacity and the history continues."""
    assert_ok(runs.get("extend:reference"))
    before, after = load_checkpoint(runs.root / "reference"), load_checkpoint(runs.root / "extended")
    assert after["generation"] == EXTENDED and len(after["history"]) == EXTENDED
    rows = read_metrics(runs.root / "extended")
    assert [int(row["generation"]) for row in rows] == list(range(1, EXTENDED + 1))
    assert rows[:4] == read_metrics(runs.root / "reference")
    rows_before, rows_after = (
        state["agent"]["learner"]["buffer"]["_storage"]["_storage"]["observation"][
            : state["agent"]["learner"]["buffer"]["_storage"]["_len"]
        ]
        for state in (before, after)
    )
    assert rows_after.shape[0] == rows_before.shape[0] * EXTENDED // 4
    assert torch.equal(rows_after[: rows_before.shape[0]], rows_before)  # every stored transition kept
    assert json.loads((runs.root / "extended" / "summary.json").read_text())["algo"] == "ipdqn"


# --- bad input ----------------------------------------------------------------------------------------
def test_invalid_override_names_the_field(runs):
    result = runs.get("bad_e_max")
    assert result.returncode != 0
    assert "e_max" in result.stderr and "-1" in result.stderr
    assert "allowed" in result.stderr and "[1e-30, " in result.stderr  # the allowed range
    assert "Traceback" not in result.stderr
    assert not (runs.root / "bad_e_max" / "summary.json").exists()


def test_unknown_algo_fails(runs):
    result = runs.get("unknown_algo")
    assert result.returncode != 0
    assert "no_such_algo" in result.stderr
    assert not (runs.root / "unknown_algo" / "summary.json").exists()


# --- ris-eval and loggers -------------------------------------------------------------------------------
def test_ris_eval_writes_eval_summary(runs):
    result = runs.get("eval:reference")  # the evaluation of the resume test's uninterrupted ipdqn run
    assert_ok(result)
    run_dir = runs.root / "reference"
    summary = json.loads((run_dir / "eval" / "summary.json").read_text())
    assert_summary(summary, "ipdqn")
    # the same policy under the same protocol as the run's own final evaluation
    trained = json.loads((run_dir / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert summary[key] == pytest.approx(trained[key], rel=1e-6, abs=1e-9), key
    assert_png(run_dir / "eval" / "trajectory.png")
    assert_png(run_dir / "eval" / "convergence.png")


@pytest.mark.skipif(not TENSORBOARD, reason="tensorboard is not installed")
def test_tensorboard_logger(runs):
    result = runs.get("tensorboard")
    assert_ok(result)
    run_dir = runs.root / "tensorboard"
    assert (run_dir / "summary.json").exists()
    events = list((run_dir / "logs").rglob("events.out.tfevents.*"))
    assert events, sorted(str(p) for p in run_dir.rglob("*"))
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    accumulator = EventAccumulator(str(events[0].parent))
    accumulator.Reload()
    assert "train_return_max" in accumulator.Tags()["scalars"]
    assert [event.step for event in accumulator.Scalars("train_return_max")] == list(range(1, GENERATIONS + 1))

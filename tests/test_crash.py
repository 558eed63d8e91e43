"""Runs that survive, through the command line: SIGKILL at random moments then ``resume=``, exit
code 2 with one line for bad input and bad files, and one process per run directory."""

from __future__ import annotations

import csv
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

pytestmark = pytest.mark.e2e

RIS_TRAIN = [sys.executable, "-m", "ris_torchrl.train"]
SMOKE = ["algo=ipdqn", "trainer=smoke", "trainer.progress=false", "threads=1"]
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
ENV.pop("HYDRA_FULL_ERROR", None)
TIMEOUT = 300
KILLS = 4
GENERATIONS = 12


def ris_train(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*RIS_TRAIN, *map(str, args)], cwd=cwd, env=ENV, capture_output=True, text=True, timeout=TIMEOUT
    )


def assert_one_line_error(result: subprocess.CompletedProcess, *words: str):
    assert result.returncode == 2, result.stderr[-2000:]
    assert "Traceback" not in result.stderr, result.stderr[-2000:]
    assert all(word in result.stderr for word in words), result.stderr[-2000:]


def rows(run_dir: Path) -> int:
    try:
        return max(0, len((run_dir / "metrics.csv").read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def test_sigkill_at_random_moments_then_resume_loses_nothing(tmp_path):
    """KILLS SIGKILLs at seeded random moments, each followed by ``resume=`` (or a fresh start
    before the first checkpoint): the first during start-up, the others a random 0-0.4 s after a
    random generation's row appears (inside its rollout, updates, evaluation or checkpoint write).
    The checkpoint on disk always loads, and the last run finishes with the full history."""
    run_dir = tmp_path / "run"
    command = [*SMOKE, f"trainer.generations={GENERATIONS}", "trainer.checkpoint_every=1", f"hydra.run.dir={run_dir}"]
    rng = random.Random(1234)
    kills = 0
    for attempt in range(KILLS):
        resume = [f"resume={run_dir}"] if (run_dir / "checkpoint.pt").exists() else []
        before = torch.load(run_dir / "checkpoint.pt", weights_only=True)["generation"] if resume else 0
        process = subprocess.Popen(
            [*RIS_TRAIN, *command, *resume], cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        if attempt == 0:
            time.sleep(rng.uniform(0.5, 3.0))  # imports, config, env and agent construction
        else:
            last = GENERATIONS - 3  # leaves the run 3 generations to be killed in
            target = rng.randint(min(rows(run_dir) + 1, last), last)
            deadline = time.monotonic() + TIMEOUT
            while rows(run_dir) < target and process.poll() is None and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(rng.uniform(0.0, 0.4))
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
            kills += 1
        process.communicate(timeout=TIMEOUT)
        if (run_dir / "checkpoint.pt").exists():
            state = torch.load(run_dir / "checkpoint.pt", weights_only=True)  # never partial
            assert before <= state["generation"] <= GENERATIONS
            assert len(state["history"]) == state["generation"]
    assert kills == KILLS, f"{KILLS - kills} runs ended before their kill"
    resume = [f"resume={run_dir}"] if (run_dir / "checkpoint.pt").exists() else []
    final = ris_train(*command, *resume, cwd=tmp_path)
    assert final.returncode == 0, final.stderr[-3000:]
    state = torch.load(run_dir / "checkpoint.pt", weights_only=True)
    assert state["generation"] == GENERATIONS
    assert [row["generation"] for row in state["history"]] == list(range(1, GENERATIONS + 1))
    assert (run_dir / "summary.json").is_file()
    assert not list(run_dir.glob(".checkpoint.pt.*.tmp"))  # a killed write's temporary file is cleaned up
    # value for value the run that was never killed (timings aside)
    whole = tmp_path / "uninterrupted"
    command[-1] = f"hydra.run.dir={whole}"
    assert ris_train(*command, cwd=tmp_path).returncode == 0
    assert json.loads((run_dir / "summary.json").read_text()) == json.loads((whole / "summary.json").read_text())
    assert metrics_values(run_dir) == metrics_values(whole)


def metrics_values(run_dir: Path) -> list[dict[str, str]]:
    """metrics.csv without its wall-time columns."""
    with (run_dir / "metrics.csv").open() as stream:
        return [{k: v for k, v in row.items() if not k.endswith("_s")} for row in csv.DictReader(stream)]


def test_bad_input_through_the_cli_exits_2_with_one_line(tmp_path):
    assert_one_line_error(ris_train(*SMOKE, "env.n_devices=abc", cwd=tmp_path), "n_devices")
    assert_one_line_error(ris_train(*SMOKE, "algo.population=1", cwd=tmp_path), "algo.population=1", "allowed")
    assert_one_line_error(ris_train(*SMOKE, "env.no_such_field=1", cwd=tmp_path), "no_such_field")
    written = [p for name in ("config.yaml", "metrics.csv", "checkpoint.pt") for p in tmp_path.glob(f"runs/*/*/{name}")]
    assert not written, written  # no run started (Hydra's own .hydra/ and train.log aside)


def test_resume_of_a_broken_run_exits_2_naming_the_file(tmp_path):
    run_dir = tmp_path / "run"
    assert ris_train(*SMOKE, f"hydra.run.dir={run_dir}", cwd=tmp_path).returncode == 0
    (run_dir / "checkpoint.pt").write_bytes((run_dir / "checkpoint.pt").read_bytes()[:1000])
    assert_one_line_error(ris_train(f"resume={run_dir}", cwd=tmp_path), "checkpoint.pt", "not a readable checkpoint")
    (run_dir / "config.yaml").write_text("algo: [unclosed\n")
    assert_one_line_error(ris_train(f"resume={run_dir}", cwd=tmp_path), "config.yaml")
    # a new run into a directory that holds a run is refused too
    assert_one_line_error(ris_train(*SMOKE, f"hydra.run.dir={run_dir}", cwd=tmp_path), "already holds a run")


def test_a_second_run_in_the_same_directory_is_refused(tmp_path):
    run_dir = tmp_path / "run"
    first = subprocess.Popen(
        [*RIS_TRAIN, *SMOKE, "trainer.generations=30", f"hydra.run.dir={run_dir}"],
        cwd=tmp_path,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + TIMEOUT
        while not (run_dir / "config.yaml").exists():  # the first holds the lock once it writes
            assert first.poll() is None and time.monotonic() < deadline, "the first run did not start"
            time.sleep(0.05)
        second = ris_train(*SMOKE, f"hydra.run.dir={run_dir}", cwd=tmp_path)
        assert_one_line_error(second, "in use by another ris-train", f"pid {first.pid}")
    finally:
        first.kill()
        first.communicate()


SWEEP = [
    "-m",
    "+experiment=smoke/compare",
    "launcher=serial",
    "algo=ipdqn,random",
    "seed=0,1",
    "trainer.checkpoint_every=1",
    "trainer.generations=8",
]
BUDGET = "trainer.checkpoint_every=1,trainer.generations=8"  # in the run directories' names


def test_a_killed_sweep_continues_with_the_same_command(tmp_path):
    """SIGKILL to the launcher and its jobs during the sweep's second run; ``ris-report --status``
    then names the finished, interrupted and missing runs, and the same command finishes the sweep:
    every run equals the run of an uninterrupted sweep (the finished one kept, not run again)."""
    from ris_torchrl.checkpoint import locked
    from ris_torchrl.report.status import status_text

    sweep = tmp_path / "sweep"
    command = [*RIS_TRAIN, *SWEEP, f"hydra.sweep.dir={sweep}"]
    runs = [f"algo={algo},seed={seed},{BUDGET}" for algo in ("ipdqn", "random") for seed in (0, 1)]
    first, second = sweep / runs[0], sweep / runs[1]
    launcher = subprocess.Popen(
        command, cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    deadline = time.monotonic() + TIMEOUT
    while rows(second) < 3 and launcher.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(launcher.pid, signal.SIGKILL)  # the launcher's process group: it and its jobs
    launcher.communicate(timeout=TIMEOUT)
    assert (first / "summary.json").is_file() and not (second / "summary.json").exists()
    kept = (first / "summary.json").stat().st_mtime_ns
    status = status_text(sweep)
    assert "4 runs: 1 finished, 0 running, 1 interrupted, 2 not started" in status, status
    assert f"interrupted  {runs[1]}  generation {rows(second)}/8" in status, status
    assert f"not started  {runs[2]}" in status and f"not started  {runs[3]}" in status, status
    with locked(second):  # a ris-train at work in it
        assert "1 running, 0 interrupted" in status_text(sweep)

    again = subprocess.run(command, cwd=tmp_path, env=ENV, capture_output=True, text=True, timeout=TIMEOUT)
    assert again.returncode == 0, again.stderr[-3000:]
    assert f"finished already: {first}" in again.stdout
    assert (first / "summary.json").stat().st_mtime_ns == kept
    assert "4 finished" in status_text(sweep) and "all runs finished" in status_text(sweep)

    whole = tmp_path / "uninterrupted"
    uninterrupted = subprocess.run(
        [*command[:-1], f"hydra.sweep.dir={whole}"], cwd=tmp_path, env=ENV, capture_output=True, timeout=TIMEOUT
    )
    assert uninterrupted.returncode == 0
    for run in runs:
        assert json.loads((sweep / run / "summary.json").read_text()) == json.loads(
            (whole / run / "summary.json").read_text()
        )
        assert metrics_values(sweep / run) == metrics_values(whole / run)


def test_a_sweep_refuses_a_run_directory_of_another_config(tmp_path):
    """The same sweep directory with a changed setting that does not name the runs: refused, naming the setting."""
    sweep = tmp_path / "sweep"
    base = [*SWEEP[:3], "algo=random", "seed=0", f"hydra.sweep.dir={sweep}"]
    assert ris_train(*base, cwd=tmp_path).returncode == 0
    changed = ris_train(
        *base,
        "hydra.job.config.override_dirname.exclude_keys=[experiment,launcher,env.z_min]",
        "env.z_min=1000",
        cwd=tmp_path,
    )
    assert_one_line_error(changed, "already holds a run", "differs from this job's in env.z_min")

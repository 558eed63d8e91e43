"""``ris-train``'s loop in process (the fast tier): one method of each kind writes its run
directory, and a finished run resumes with a larger budget. The command lines themselves (exit
codes, SIGINT, every method, sweeps) are the e2e tests of test_cli.py and test_experiments.py."""

from __future__ import annotations

import json

import pytest
import torch
from hydra import compose, initialize_config_module

import ris_torchrl.train as ris_train
from ris_torchrl.checkpoint import load

SMOKE = ["trainer=smoke", "trainer.progress=false", "threads=1"]


def config(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=[*SMOKE, *overrides])


@pytest.mark.parametrize("algo", ["ipdqn", "pddpg", "dqn", "greedy"])
def test_one_method_of_each_kind_writes_its_run_directory(tmp_path, algo):
    summary = ris_train.train(config(f"algo={algo}"), tmp_path)
    assert summary["algo"] == algo and summary["aoi"] >= 1.0
    assert json.loads((tmp_path / "summary.json").read_text()) == pytest.approx(summary)
    for name in ("config.yaml", "metrics.csv", "trajectory.png", "convergence.png"):
        assert (tmp_path / name).is_file(), name
    if algo != "greedy":
        state = load(tmp_path)
        assert state["generation"] == config().trainer.generations
        assert all(torch.isfinite(v).all() for v in state["agent"]["learner"]["loss"].values())


def stored_observations(state) -> torch.Tensor:
    """The observations the replay storage holds, up to its length."""
    storage = state["agent"]["learner"]["buffer"]["_storage"]
    return storage["_storage"]["observation"][: storage["_len"]]


def test_resume_with_a_larger_budget_continues(tmp_path):
    """The replay buffer grows with the budget and keeps every stored transition (the storage
    of the old capacity used to stay, the writer overwriting its first rows)."""
    ris_train.train(config("algo=ipdqn", "trainer.generations=2"), tmp_path)
    before = stored_observations(load(tmp_path))
    ris_train.train(config("algo=ipdqn", "trainer.generations=3", f"resume={tmp_path}"), tmp_path)
    state = load(tmp_path)
    assert state["generation"] == 3 and [row["generation"] for row in state["history"]] == [1, 2, 3]
    after = stored_observations(state)
    assert after.shape[0] == before.shape[0] * 3 // 2
    assert torch.equal(after[: before.shape[0]], before)

"""``ris-train``'s loop in process (the fast tier): one method of each kind writes its run
directory, and a finished run resumes with a larger budget. The command lines themselves (exit
codes, SIGINT, every method, sweeps) are the e2e tests of test_cli.py and test_experiments.py."""

from __future__ import annotations

import json

import pytest
import torch
from hydra import compose, initialize_config_module
from tensordict import TensorDict

import ris_torchrl.train as ris_train
from ris_torchrl.checkpoint import load
from ris_torchrl.envs import RISUAVEnv
from ris_torchrl.harness import TrainingRun
from ris_torchrl.method import LearningMethod
from ris_torchrl.modules.ppo import candidate_action
from ris_torchrl.run_files import standing
from ris_torchrl.settings import run_settings

SMOKE = ["trainer=smoke", "trainer.progress=false", "threads=1"]


def config(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=[*SMOKE, *overrides])


@pytest.mark.parametrize("algo", ["ipdqn", "pddpg", "dqn", "greedy", "max_weight", "whittle", "rollout"])
def test_one_method_of_each_kind_writes_its_run_directory(tmp_path, algo):
    planner = ["algo.horizon=2", "algo.samples=2"] if algo == "rollout" else []  # a short planner
    summary = ris_train.train(config(f"algo={algo}", *planner), tmp_path)
    assert summary["algo"] == algo and summary["aoi"] >= 1.0
    assert json.loads((tmp_path / "summary.json").read_text()) == pytest.approx(summary)
    for name in ("config.yaml", "metrics.csv", "trajectory.png", "convergence.png"):
        assert (tmp_path / name).is_file(), name
    if algo not in ("greedy", "max_weight", "whittle", "rollout"):
        state = load(tmp_path)
        assert state["generation"] == config().trainer.generations
        assert all(torch.isfinite(v).all() for v in state["agent"]["learner"]["loss"].values())


def stored_observations(state) -> torch.Tensor:
    """The observations the replay storage holds, up to its length."""
    storage = state["agent"]["learner"]["buffer"]["_storage"]
    return storage["_storage"]["observation"][: storage["_len"]]


@pytest.mark.e2e  # two ris-train runs in process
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


@pytest.mark.e2e  # a whole ris-train run through its CLI entry point
def test_a_run_shows_greedy_and_random_on_its_plot_and_printout(tmp_path, monkeypatch):
    """A learner's run: the levels of references.json are what ``ris-train algo=greedy`` and
    ``algo=random`` report on the same scenario and evaluation episodes; convergence.png draws
    them dashed on each panel, and the printout names them beside the run's own figures."""
    import ris_torchrl.plotting as plotting

    drawn = {}
    save = plotting.save_figure

    def capture(fig, file, pdf=False):
        if file == tmp_path / "pdqn" / "convergence.png":
            drawn.update(
                {
                    ax.get_ylabel(): [line.get_ydata()[0] for line in ax.lines if line.get_linestyle() == "--"]
                    for ax in fig.axes
                }
            )
        return save(fig, file, pdf)

    monkeypatch.setattr(plotting, "save_figure", capture)
    scenario = ["env.z_min=2e4"]  # another scenario than the default
    # trained with the RIS off; the references keep their own phase controllers (Greedy's AO-RIS)
    summary = ris_train.train(config("algo=pdqn", "env.phase=off", *scenario), tmp_path / "pdqn")
    levels = json.loads((tmp_path / "pdqn" / "references.json").read_text())
    assert list(levels) == ["greedy", "random"]
    for name in levels:
        alone = ris_train.train(config(f"algo={name}", *scenario), tmp_path / name)
        assert levels[name] == pytest.approx({k: alone[k] for k in ("aoi", "energy_per_slot", "upload_rate", "return")})
    assert drawn["evaluation average AoI"] == pytest.approx([levels["greedy"]["aoi"], levels["random"]["aoi"]])
    assert drawn["evaluation return"] == pytest.approx([levels["greedy"]["return"], levels["random"]["return"]])
    printed = standing(summary, tmp_path / "pdqn").splitlines()
    assert [line.split()[0] for line in printed[1:]] == ["this", "Greedy", "Random"]
    assert f"{levels['greedy']['return']:.1f}" in printed[2] and f"{summary['aoi']:.2f}" in printed[1]
    assert (
        ris_train.train(config("algo=pdqn", "trainer.references=[]"), tmp_path / "none")
        and not (tmp_path / "none" / "references.json").exists()
    )


class CandidateSearch(LearningMethod):
    """A method outside the package: Greedy's candidate ``index`` at every slot, the index
    moved by one each generation (no gradient), as a `ris_torchrl.method.LearningMethod`."""

    def __init__(self, algo, trainer, system, seed, device="cpu"):
        super().__init__(algo, trainer, system, seed, device)
        self.index = torch.zeros(())
        self.env = RISUAVEnv(system, batch_size=(2,), seed=seed)

    def collect(self):
        with torch.no_grad():
            return self.env.rollout(self.system.n_slots, self.make_policy(self.current())(self.env))

    def update(self, batch):
        self.index = (self.index + 1) % 3
        return {"index": self.index.item()}

    def current(self):
        return {"actor": TensorDict({"index": self.index.clone()}), "critic": TensorDict({})}

    def make_policy(self, params):
        from ris_torchrl.policies import GreedyCandidates

        def on(env):
            candidates = GreedyCandidates(env)

            def policy(tensordict):
                discrete, params_ = candidates(tensordict)
                pick = params["actor"]["index"].long().expand(tensordict.shape)
                tensordict["action", "discrete"], tensordict["action", "params"] = candidate_action(
                    discrete, params_, pick
                )
                return tensordict

            return policy

        return on

    def state_dict(self):
        return {"agent": {"index": self.index}}

    def load_state_dict(self, state):
        self.index = state["agent"]["index"]

    def parameters(self):
        return [self.index]


def test_the_harness_runs_a_method_from_outside_the_package(tmp_path):
    """`TrainingRun.train` runs any `LearningMethod`: evaluations, the selection of the returned
    policy on validation, the checkpoint and the run's files."""
    cfg = config("algo=hppo_candidates", "trainer.generations=3", "trainer.eval_every=1")
    run = TrainingRun(run_settings(cfg), tmp_path)
    summary = run.train(CandidateSearch(None, run.trainer, run.system, cfg.seed))
    rows = [row for row in run.directory.state.history if "val_return" in row]
    best = max(rows, key=lambda row: row["val_return"])
    assert [row["index"] for row in rows] == [1.0, 2.0, 0.0]
    assert summary["selected_generation"] == best["generation"]
    assert summary["return"] == pytest.approx(best["eval_return"])
    assert load(tmp_path)["agent"]["index"] == 0.0

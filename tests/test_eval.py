"""``ris-eval`` on another scenario: another layout and another device count for the attention
policy (with Greedy's and Random's levels of that scenario beside it), one line and exit 2 where
a policy cannot run there or an override is not a setting."""

from __future__ import annotations

import json
import shutil

import pytest
import torch
from hydra import compose, initialize_config_module

import ris_torchrl.train as ris_train
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.cli import ris_eval
from ris_torchrl.policies import RolloutPolicy
from ris_torchrl.saved_runs import saved_run, trained_policy

SMOKE = ["trainer=smoke", "trainer.progress=false", "threads=1"]
pytestmark = pytest.mark.e2e  # trains two smoke runs (about 20 s)
LEVEL_KEYS = ("aoi", "energy_per_slot", "return")


def config(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=[*SMOKE, *overrides])


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A generalist (attention) run and an MLP run of PPO over the candidates, both smoke-sized."""
    root = tmp_path_factory.mktemp("eval")
    for name in ("generalist", "hppo_candidates"):
        ris_train.train(
            config(f"algo={name}", "trainer.envs=4", "algo.minibatch_size=32", "algo.epochs=1"), root / name
        )
    return root


def evaluate(run_dir, *overrides: str):
    ris_eval([str(run_dir), *overrides])


@pytest.mark.parametrize(
    "overrides",
    [
        ["env.resample_layout=false", "env.layout_seed=3"],
        ["env.n_devices=12"],
        ["scenario=two_ris", "env.n_devices=5"],
    ],
)
def test_the_generalist_runs_on_another_scenario_beside_its_greedy_and_random(trained, overrides, capsys):
    evaluate(trained / "generalist", *overrides)
    out = trained / "generalist" / "eval" / ",".join(overrides)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["algo"] == "generalist" and summary["episodes"] == 2
    levels = json.loads((out / "references.json").read_text())
    # the generalist's own env (random layouts) with the overrides on top
    scenario = ["env.resample_layout=true", *(override.replace("scenario=", "+scenario=") for override in overrides)]
    for name in ("greedy", "random"):  # what ris-train algo=<name> reports on that scenario
        run = ris_train.train(config(f"algo={name}", *scenario), trained / f"{name}-{len(overrides)}-{overrides[0]}")
        assert {k: levels[name][k] for k in LEVEL_KEYS} == {k: run[k] for k in LEVEL_KEYS}, name
    printed = capsys.readouterr().out
    assert "Greedy" in printed and str(out) in printed


def test_an_mlp_policy_on_another_device_count_is_one_line_and_exit_2(trained, capsys):
    with pytest.raises(SystemExit) as stop:
        evaluate(trained / "hppo_candidates", "env.n_devices=12")
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: env.n_devices=12 is invalid") and "allowed 10" in err and "\n" not in err


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("algo.lr=1", "'algo.lr'"),
        ("env.no_such_field=1", "'env.no_such_field'"),
        ("scenario=nowhere", "nowhere"),
        ("env.n_devices=0", "n_devices"),
        ("layout_seed", "key=value"),
    ],
)
def test_a_bad_override_is_one_line_and_exit_2(trained, override, named, capsys):
    with pytest.raises(SystemExit) as stop:
        evaluate(trained / "generalist", override)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and named in err and "\n" not in err


def test_a_checkpoint_that_does_not_fit_the_network_is_one_line_and_exit_2(trained, tmp_path, capsys):
    """A run directory whose config asks for another network than its checkpoint holds (here a
    wider embedding) is refused before evaluating, naming the parameter that differs."""
    run = tmp_path / "edited"
    shutil.copytree(trained / "generalist", run)
    config = (run / "config.yaml").read_text()
    (run / "config.yaml").write_text(config.replace("embed_dim: 16", "embed_dim: 32"))
    with pytest.raises(SystemExit) as stop:
        evaluate(run)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: the checkpoint's parameters do not fit this network: ") and "\n" not in err
    assert "in the checkpoint and" in err


def test_a_run_written_before_a_setting_existed_evaluates_as_it_behaved(trained, tmp_path, capsys):
    """A run of PPO over the candidates whose config predates ``algo.obs_norm`` (the line removed)
    is evaluated as the run behaved (without input normalisation): the same result as with it."""
    evaluate(trained / "hppo_candidates", "env.layout_seed=3")
    with_setting = json.loads(capsys.readouterr().out.split("\n}")[0] + "}")
    run = tmp_path / "older"
    shutil.copytree(trained / "hppo_candidates", run)
    config = (run / "config.yaml").read_text()
    assert "  obs_norm: false\n" in config
    (run / "config.yaml").write_text(config.replace("  obs_norm: false\n", ""))
    evaluate(run, "env.layout_seed=3")
    assert json.loads(capsys.readouterr().out.split("\n}")[0] + "}") == with_setting


def test_the_rollout_planner_builds_on_a_trained_run(trained, monkeypatch):
    """``algo.base=<run dir>``: the run's policy acts in the simulations and its own action is
    the first candidate, kept where every candidate scores the same; the generalist plans on a
    layout of 6 devices, the MLP policy is refused there in one line naming the setting."""
    run = trained / "generalist"
    env = RISUAVEnv(SystemConfig(n_slots=5, n_devices=6), batch_size=(2,), seed=0)
    planner = RolloutPolicy(env, base=str(run), horizon=5, samples=2, seed=1)
    state = env.reset()
    planned = planner(state.clone())
    assert planned["action", "params"].shape == (2, 18) and (planned["action", "discrete"] < 6).all()
    own = trained_policy(*saved_run(run)[:2])(env)(state.clone())
    monkeypatch.setattr(planner, "scores", lambda td, discrete, params: torch.zeros(discrete.shape))
    kept = planner(state.clone())
    assert torch.equal(kept["action", "discrete"], own["action", "discrete"])
    assert torch.equal(kept["action", "params"], own["action", "params"])
    with pytest.raises(ValueError, match="env.n_devices=6 is invalid for this hppo_candidates policy: allowed 10"):
        RolloutPolicy(env, base=str(trained / "hppo_candidates"), horizon=2, samples=2)
    with pytest.raises(ValueError, match="base='nowhere' is invalid: allowed one of greedy, max_weight, whittle"):
        RolloutPolicy(env, base="nowhere")


def test_the_generalist_in_its_symmetric_views_acts_with_one_of_the_envs_own_candidates(trained):
    """The generalist in its eight views picks one of the env's own candidates (absolute moves: a
    view's frame would show). The maps and the choice over the views: tests/test_augmentation.py."""
    from ris_torchrl.augmentation import SymmetricPolicy

    env = RISUAVEnv(SystemConfig(n_slots=5, n_devices=6, move_frame="absolute"), batch_size=(2,), seed=0)
    state = env.reset()
    generalist = trained_policy(*saved_run(trained / "generalist")[:2])
    acted = SymmetricPolicy(env, str(trained / "generalist"))(state.clone())
    single = generalist(env)(state.clone())
    for i in range(2):
        options = [(single["candidates", "discrete"][i, k], single["candidates", "params"][i, k]) for k in range(8)]
        assert any(
            torch.equal(acted["action", "discrete"][i], d) and torch.equal(acted["action", "params"][i], p)
            for d, p in options
        )

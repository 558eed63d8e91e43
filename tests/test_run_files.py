"""The files of a run directory besides its checkpoint, and the reference levels written there."""

import csv
import dataclasses
import json

from hydra import compose, initialize_config_module

import ris_torchrl.train  # noqa: F401  (the ConfigStore's schemas, as ris-train registers them)
from ris_torchrl import run_files
from ris_torchrl.envs import RISUAVEnv, SystemConfig
from ris_torchrl.schemas import TrainerSettings
from ris_torchrl.settings import run_settings

TRAINER_FIELDS = [field.name for field in dataclasses.fields(TrainerSettings)]


def test_reference_levels_evaluate_each_reference_with_its_own_env_settings_on_the_runs_protocol(monkeypatch):
    """Greedy with AO phases and Random with random phases (their YAMLs' env) on top of the run's
    env, on trainer.eval_episodes of trainer.eval_seed; Random seeded by the run's seed."""
    evaluated = []

    def evaluate(make_policy, system, episodes, seed, device):
        policy = make_policy(RISUAVEnv(system, batch_size=(1,)))
        drawn = policy.generator.initial_seed() if hasattr(policy, "generator") else None
        evaluated.append((type(policy).__name__, system.phase, system.n_devices, drawn, episodes, seed, device))
        return {"aoi": 1.0, "energy_per_slot": 2.0, "upload_rate": 0.5, "return": -3.0, "clipped": 9.0}, None, None

    monkeypatch.setattr(run_files, "evaluate", evaluate)
    trainer = TrainerSettings(**{**dict.fromkeys(TRAINER_FIELDS), "references": ["greedy", "random"]})
    trainer.eval_episodes, trainer.eval_seed = 3, 7
    levels = run_files.reference_levels(SystemConfig(n_devices=4, phase="off"), trainer, 11, "cpu")
    assert evaluated == [("GreedyPolicy", "ao", 4, None, 3, 7, "cpu"), ("RandomPolicy", "random", 4, 11, 3, 7, "cpu")]
    reported = {"aoi": 1.0, "energy_per_slot": 2.0, "upload_rate": 0.5, "return": -3.0}
    assert levels == {"greedy": reported, "random": reported}


def test_metrics_csv_has_the_union_of_the_rows_columns_in_first_seen_order(tmp_path):
    """A row without a column leaves its cell empty."""
    run_files.write_metrics(tmp_path, [{"generation": 0, "loss": 1.5}, {"generation": 1, "eval_aoi": 3.0}])
    with (tmp_path / "metrics.csv").open() as stream:
        assert list(csv.reader(stream)) == [["generation", "loss", "eval_aoi"], ["0", "1.5", ""], ["1", "", "3.0"]]


def test_finish_writes_the_run_directory_with_the_summary_last(tmp_path, monkeypatch):
    """metrics.csv, the trajectory, references.json (only with levels), the convergence plot with
    the levels under their methods' labels, then summary.json: the method, the summary, the commit;
    in a new directory or one that exists."""
    written, plotted = [], {}
    original = run_files.checkpoint.write_text_atomic

    def write_text_atomic(path, text):
        written.append(path.name)
        original(path, text)

    def plot_curves(x, panels, path, levels):
        plotted.update(x=x, panels=panels, levels=levels)

    monkeypatch.setattr(run_files.checkpoint, "write_text_atomic", write_text_atomic)
    monkeypatch.setattr(run_files, "provenance", lambda: {"commit": "abc", "date": "2026-01-01"})
    monkeypatch.setattr(run_files, "save_trajectory", lambda rollout, env, path, title: plotted.update(title=title))
    monkeypatch.setattr(run_files, "plot_curves", plot_curves)
    history = [
        {"generation": 0},
        {"generation": 10, "eval_aoi": 5.0, "eval_return": -1.0, "eval_energy_per_slot": 80.0},
    ]
    levels = {"greedy": {"aoi": 4.0, "energy_per_slot": 90.0, "return": -2.0}}
    run_dir = tmp_path / "new" / "run"
    summary = run_files.finish(run_dir, "ipdqn", {"aoi": 5.0}, "rollout", "env", history, levels)
    assert summary == {"algo": "ipdqn", "aoi": 5.0, "commit": "abc", "date": "2026-01-01"}
    assert written == ["metrics.csv", "references.json", "summary.json"]
    assert (run_dir / "summary.json").read_text() == json.dumps(summary, indent=2)
    assert (run_dir / "references.json").read_text() == json.dumps(levels, indent=2)
    assert run_files.read_levels(run_dir) == levels
    assert plotted["title"] == "ipdqn: evaluation episode 0" and plotted["x"] == [10]
    assert plotted["panels"] == {
        "evaluation return": [-1.0],
        "evaluation average AoI": [5.0],
        "evaluation UAV energy per slot (J)": [80.0],
    }
    assert plotted["levels"] == {"Greedy": [-2.0, 4.0, 90.0]}
    written.clear()
    (tmp_path / "other").mkdir()  # a run directory that holds its checkpoint already
    run_files.finish(tmp_path / "other", "ipdqn", {"aoi": 5.0}, "rollout", "env", history)
    assert written == ["metrics.csv", "summary.json"] and run_files.read_levels(tmp_path / "other") == {}


def test_the_test_set_is_evaluated_with_the_runs_protocol_beside_the_reference_levels(tmp_path, monkeypatch):
    """Each test scenario typed at the run's start as its fixed layout, evaluated on
    trainer.eval_episodes of trainer.eval_seed beside the reference levels on that scenario;
    test.json holds the policy's and each reference's aoi, energy per slot and return, and the
    policy's decision time."""
    evaluated, referenced = [], []

    def evaluate(make_policy, system, episodes, seed, device):
        evaluated.append((system, make_policy, episodes, seed, device))
        summary = {"aoi": float(system.layout_seed), "energy_per_slot": 2.0, "return": -3.0, "upload_rate": 0.5}
        return summary, None, None

    reference = {"aoi": 4.0, "energy_per_slot": 5.0, "return": -6.0, "upload_rate": 0.1}

    def levels(system, trainer, seed, device):
        referenced.append((system, trainer.eval_episodes, trainer.eval_seed, seed, device))
        return {"greedy": reference}

    monkeypatch.setattr(run_files, "evaluate", evaluate)
    monkeypatch.setattr(run_files, "reference_levels", levels)
    protocol = ["trainer.eval_seed=7", "trainer.eval_episodes=3", "seed=11", "env.resample_layout=true"]
    test = ["+test.layouts=1", "+test.first_layout=1000", "+test.scenarios=[two_ris]"]
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=["algo=greedy", *protocol, *test])
    results = run_files.evaluate_test_set(run_settings(cfg), "make_policy", tmp_path)
    assert [protocol for _, *protocol in evaluated] == [["make_policy", 3, 7, "cpu"]] * 2
    systems = [system for system, *_ in evaluated]
    assert [(system, 3, 7, 11, "cpu") for system in systems] == referenced
    layouts = [(s.layout_seed, s.resample_layout, s.resample_ris) for s in systems]
    assert layouts == [(1000, False, False), (0, False, False)]
    assert systems[1].ris_positions == [[100.0, 300.0, 20.0], [300.0, 100.0, 20.0]]
    greedy = {"aoi": 4.0, "energy_per_slot": 5.0, "return": -6.0}
    expected = {
        "layout1000": {"policy": {"aoi": 1000.0, "energy_per_slot": 2.0, "return": -3.0}, "greedy": greedy},
        "two_ris": {"policy": {"aoi": 0.0, "energy_per_slot": 2.0, "return": -3.0}, "greedy": greedy},
    }
    assert json.loads((tmp_path / "test.json").read_text()) == results
    for name in expected:  # the policy's decision time: ms per slot and episode of its evaluation
        assert 0.0 <= results[name]["policy"].pop("decision_ms") < 1000.0
    assert results == expected

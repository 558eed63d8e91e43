"""The experiments of conf/experiment: each full config composes to its sweep, and each smoke
variant runs the whole pipeline (joblib multirun, ris-report, figures) so the reproduction cannot rot."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose as hydra_compose
from hydra import initialize_config_module
from omegaconf import OmegaConf

import ris_torchrl.train  # noqa: F401  (registers the env config node)
from ris_torchrl import scenarios
from ris_torchrl.envs import SystemConfig
from ris_torchrl.report import report
from ris_torchrl.train import flatten

RIS_TRAIN = Path(sys.executable).parent / "ris-train"
EXPERIMENTS = {
    "compare": "bars.png",
    "learning": "bars.png",
    "lr": "convergence.png",
    "convergence": "convergence.png",
    "zmin": "sweep.png",
    "emax": "sweep.png",
    "trajectory": "trajectory.png",
    "pareto": "pareto.png",
    "ablation": "bars.png",
    "beat_greedy": "pareto.png",
    "scenarios": "bars.png",
    "generalize": "heldout.png",
    "gap": "gap.png",
    "gap_tuned": "gap.png",
    "greedy_parts": "bars.png",
    "specialists": None,  # its held-out figure is drawn beside a generalize sweep
}  # smoke/phases runs in test_docs.py::test_reproduce, through the reproduce tutorial
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def compose(*overrides: str) -> dict:
    """The config ``ris-train`` composes for the overrides, with its ``hydra`` node."""
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        config = hydra_compose("config", overrides=list(overrides), return_hydra_config=True)
    return OmegaConf.to_container(config)


def test_full_experiments_sweep_seeds_and_methods():
    hydra = compose("+experiment=compare")["hydra"]
    assert "JoblibLauncher" in hydra["launcher"]["_target_"] and hydra["launcher"]["n_jobs"] == 2
    params = hydra["sweeper"]["params"]
    assert params["seed"] == "range(5)"
    assert set(params["algo"].split(",")) == {
        "ipdqn",
        "gapdqn",
        "pdqn",
        "mpdqn",
        "pddpg",
        "dqn",
        "random",
        "fixed",
        "greedy",
    }
    assert len(compose("+experiment=zmin")["hydra"]["sweeper"]["params"]["env.z_min"].split(",")) >= 5
    assert "ipdqn_no_eh" in compose("+experiment=emax")["hydra"]["sweeper"]["params"]["algo"]


ABLATION_CHANGES = {  # each row of the ablation: exactly these settings differ from AO-IPDQN as shipped
    "absolute_moves": {"env.move_frame": "absolute", "algo.actor_trains": "all"},
    "whole_window_upload": {"env.energy_accounting": "corrected"},
    "paper_energy": {"env.energy_accounting": "paper"},
    "uniform_exploration": {"algo.explore_params": "uniform", "algo.param_noise_std": 0.1},
    "mid_range_charge": {"algo.initial_delta": None},
    "no_shaping": {"algo.aoi_shaping": False},
    "actor_all_params": {"algo.actor_trains": "all"},
    "no_offsets": {"env.observe_offsets": False},
    "corner_starts": {"trainer.exploring_starts": False},
}


def test_ablation_switches_back_one_deviation_per_row():
    sweep = compose("+experiment=ablation")["hydra"]["sweeper"]["params"]
    assert sweep["ablation"].split(",") == ["none", *ABLATION_CHANGES] and sweep["seed"] == "range(5)"

    def settings(row: str) -> dict:
        config = compose("+experiment=ablation", f"ablation={row}")
        return flatten({part: config[part] for part in ("env", "algo", "trainer")})

    shipped = settings("none")
    default = flatten({part: compose("algo=ipdqn")[part] for part in ("env", "algo")})
    assert {key: shipped[key] for key in default} == default  # the first row is the shipped method
    for row, changes in ABLATION_CHANGES.items():
        config = settings(row)
        changed = {key: config[key] for key in config if config[key] != shipped[key] and key != "algo.name"}
        assert changed == changes, row
        assert config["algo.name"] == "ipdqn-" + row.replace("_", "-")


PAPER_EXPERIMENTS = [
    n
    for n in EXPERIMENTS
    if n not in ("learning", "scenarios", "generalize", "gap", "gap_tuned", "greedy_parts", "specialists")
]  # greedy_parts: deterministic, one seed; specialists and gap_tuned: one seed a layout


@pytest.mark.parametrize("name", [*PAPER_EXPERIMENTS, "phases"])
def test_paper_experiments_run_at_the_default_budget_with_five_seeds(name):
    config = compose(f"+experiment={name}")
    assert config["trainer"]["generations"] == compose()["trainer"]["generations"]
    assert config["hydra"]["sweeper"]["params"]["seed"] == "range(5)"


def test_generalize_trains_the_generalist_on_random_layouts_and_tests_on_held_out_ones():
    """Without -m, +experiment=generalize is one generalist run with the experiment's test set:
    20 fixed layouts from seed 1000 (none of them the training or validation stream's) and the suite."""
    config = compose("+experiment=generalize", "seed=0")
    assert (config["algo"]["name"], config["algo"]["network"], config["env"]["resample_layout"]) == (
        "generalist",
        "attention",
        True,
    )
    assert config["test"] == {"layouts": 20, "first_layout": 1000, "scenarios": ["default", *SCENARIO_CHANGES]}
    assert config["hydra"]["sweeper"]["params"]["seed"] == "range(5)"
    specialists = compose("+experiment=specialists")
    assert specialists["algo"]["name"] == "hppo_candidates" and not specialists["env"]["resample_layout"]
    layouts = specialists["hydra"]["sweeper"]["params"]["env.layout_seed"].split(",")
    assert all(1000 <= int(seed) < 1020 for seed in layouts)


def test_gap_tuned_trains_on_each_held_out_layout_and_tests_there_only():
    """+experiment=gap_tuned: one run a held-out layout of generalize's test set, each on that one
    layout, tested on it alone, in a directory named by it."""
    config = compose("+experiment=gap_tuned", "env.layout_seed=1007")
    assert not config["env"]["resample_layout"] and config["algo"]["name"] == "generalist"
    assert OmegaConf.create(config).test == {"layouts": 1, "first_layout": 1007, "scenarios": []}
    sweep = config["hydra"]["sweeper"]["params"]
    assert (sweep["env.layout_seed"], sweep["seed"]) == ("range(1000,1020)", "0")
    assert config["hydra"]["sweep"]["subdir"] == "layout${env.layout_seed}"


def test_the_test_set_is_fixed_layouts_whatever_the_run_trained_on():
    """A run trained on resampled device and RIS positions is tested on fixed ones: each test
    scenario's system draws neither, and the held-out layouts differ from one another."""
    config = OmegaConf.create(compose("+experiment=generalize", "seed=0", "env.resample_ris=true"))
    assert config.env.resample_layout and config.env.resample_ris
    systems = {
        name: SystemConfig.from_config(scenarios.with_overrides(config, overrides).env)
        for name, overrides in scenarios.test_set(config).items()
    }
    assert len(systems) == 20 + 5
    assert not any(system.resample_layout or system.resample_ris for system in systems.values())
    assert len({systems[f"layout{seed}"].layout_seed for seed in range(1000, 1020)}) == 20


def test_greedy_parts_switches_each_part_of_greedy_alone_and_together():
    config = compose("+experiment=greedy_parts")
    params = config["hydra"]["sweeper"]["params"]
    assert (params["algo"], params["algo.ris_waypoint"], params["algo.schedule"]) == (
        "greedy",
        "true,false",
        "ready,target",
    )
    assert (config["report"]["series"], config["report"]["x"]) == ("algo.ris_waypoint", "algo.schedule")


def test_hybrid_ppo_runs_at_its_own_budget_unless_told_otherwise():
    assert (compose("algo=hppo")["trainer"]["generations"], compose("algo=hppo")["trainer"]["envs"]) == (50, 512)
    assert compose("algo=hppo_candidates")["trainer"]["generations"] == 80
    assert compose("algo=hppo_candidates", "trainer=smoke")["trainer"]["generations"] == 3
    assert compose("+experiment=beat_greedy", "algo=hppo_candidates")["trainer"]["generations"] == 80
    assert compose("algo=ipdqn")["trainer"]["generations"] == 150


SCENARIO_CHANGES = {  # each scenario of the suite: exactly these env fields differ from the default
    "devices20": {"n_devices": 20},
    "layout1": {"layout_seed": 1},
    "two_ris": {"ris_positions": [[100.0, 300.0, 20.0], [300.0, 100.0, 20.0]]},
    "tight_emax": {"e_max": 1e-6},
}


def test_the_scenario_suite_changes_one_thing_per_scenario():
    sweep = compose("+experiment=scenarios")["hydra"]["sweeper"]["params"]
    assert sweep["scenario"].split(",") == ["default", *SCENARIO_CHANGES] and sweep["seed"] == "range(3)"
    default = compose("+experiment=scenarios")["env"]
    assert default == compose()["env"]
    for name, changes in SCENARIO_CHANGES.items():
        config = compose("+experiment=scenarios", f"scenario={name}")
        assert config["scenario"]["name"] == name
        assert {k: v for k, v in config["env"].items() if v != default[k]} == changes, name


def test_slurm_launcher_is_one_override_away():
    config = compose("+experiment=compare", "launcher=slurm")
    assert config["hydra"]["launcher"]["_target_"].endswith("SlurmLauncher")
    local = compose("+experiment=compare", "launcher=submitit_local")["hydra"]["launcher"]
    assert (
        local["_target_"].endswith("LocalLauncher")
        and local["submitit_folder"] == config["hydra"]["launcher"]["submitit_folder"]
    )
    assert config["threads"] == 1 and config["trainer"]["generations"] == compose()["trainer"]["generations"]


@pytest.mark.e2e
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_smoke_experiment_end_to_end(name, tmp_path):
    """compare runs on its joblib launcher as shipped; the others in-process (the basic launcher)
    to spare the workers' imports (launcher=serial)."""
    sweep = tmp_path / name
    launcher = [] if name == "compare" else ["launcher=serial"]
    result = subprocess.run(
        [RIS_TRAIN, "-m", f"+experiment=smoke/{name}", f"hydra.sweep.dir={sweep}", *launcher],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    rows = report([sweep], tmp_path / "report")
    markdown = (tmp_path / "report" / "results.md").read_text()
    assert rows and all(row["n"] >= 1 for row in rows)
    assert "Missing runs" not in markdown
    if EXPERIMENTS[name] is not None:
        assert (tmp_path / "report" / EXPERIMENTS[name]).stat().st_size > 0
        assert (tmp_path / "report" / EXPERIMENTS[name]).with_suffix(".pdf").stat().st_size > 0


@pytest.mark.e2e
def test_the_cluster_path_runs_through_submitit_local(tmp_path):
    """launcher=submitit_local: Hydra's submitit launcher with the local executor (the task
    pickled, a job array, logs under .submitit/) as launcher=slurm would submit it; then ris-report."""
    sweep = tmp_path / "sweep"
    command = [RIS_TRAIN, "-m", "+experiment=smoke/compare", "launcher=submitit_local", "algo=pdqn,random", "seed=0"]
    result = subprocess.run(
        [*command, f"hydra.sweep.dir={sweep}"], capture_output=True, text=True, env=ENV, timeout=600
    )
    assert result.returncode == 0, result.stderr[-3000:]
    logs = list(sweep.glob(".submitit/*/*_log.out"))
    assert len(logs) == 2 and all("run directory:" in log.read_text() for log in logs)
    rows = report([sweep], tmp_path / "report")
    assert {row["algo.name"] for row in rows} == {"pdqn", "random"}
    assert "Missing runs" not in (tmp_path / "report" / "results.md").read_text()


def test_ipdqn_literal_switches_every_learning_deviation_back():
    config = compose("algo=ipdqn_literal")
    algo, env = config["algo"], config["env"]
    assert (env["move_frame"], env["energy_accounting"]) == ("absolute", "corrected")
    assert (algo["explore_params"], algo["param_noise_std"], algo["initial_delta"]) == ("uniform", 0.1, None)
    assert (algo["aoi_shaping"], algo["actor_trains"], algo["actor_blocks"]) == (False, "all", "all")
    default = compose("algo=ipdqn")
    assert (default["env"]["move_frame"], default["algo"]["actor_trains"]) == ("toward", "charge")


def test_help_names_the_command_and_every_method_first():
    """``ris-train --help``: the command, then one line per ``algo=`` of conf/algo, then Hydra's groups."""
    result = subprocess.run([RIS_TRAIN, "--help"], capture_output=True, text=True, env=ENV, timeout=120)
    assert result.returncode == 0 and result.stdout.startswith("ris-train: "), result.stdout[:500]
    methods = result.stdout.split("== Methods (algo=) ==")[1].split("== Configuration groups")[0]
    listed = [line.split()[0] for line in methods.strip().splitlines()]
    algos = sorted(path.stem for path in (Path(ris_torchrl.train.__file__).parent / "conf" / "algo").glob("*.yaml"))
    assert sorted(listed) == algos
    assert "launcher: local, serial, slurm, submitit_local" in result.stdout


@pytest.mark.e2e  # two subprocesses, one loading torch (about 6 s)
def test_help_is_hydras_without_loading_torch():
    """``ris-train --help`` prints what Hydra's help would (the app run as ``python -m``), from a
    module that does not import torch."""
    fast = subprocess.run([RIS_TRAIN, "--help"], capture_output=True, text=True, env=ENV, timeout=120)
    hydra = subprocess.run(
        [sys.executable, "-m", "ris_torchrl.train", "--help"], capture_output=True, text=True, env=ENV, timeout=120
    )
    assert fast.stdout.rstrip() == hydra.stdout.rstrip() and "== Options ==" in fast.stdout
    code = "import sys, ris_torchrl.cli; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.split() == ["False"]

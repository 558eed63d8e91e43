"""Bad input and bad files, in process: every override is validated before a run starts, with
one line naming the key and the allowed range; unreadable run files name the file; a diverging
run stops with the generation and the loss and keeps its last good checkpoint."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest
import torch
from hydra import compose, initialize_config_module
from hydra.errors import HydraException
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf.errors import OmegaConfBaseException

import ris_torchrl.train as ris_train
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.checkpoint import RunFileError, load, load_config, locked
from ris_torchrl.cli import ris_eval
from ris_torchrl.loops import OffPolicyMethod
from ris_torchrl.report import report
from ris_torchrl.rules import rules_of
from ris_torchrl.schemas import ReplayTrainerSettings
from ris_torchrl.settings import check_settings, run_settings

SMOKE = ["trainer=smoke", "trainer.progress=false", "threads=1"]
FIELDS = [field.name for field in dataclasses.fields(SystemConfig)]
BAD = ["abc", "nan", "inf", "-1", "0", "-1e40", "1e40", "2.5", "[1,2]", "null", "true"]


def compose_and_check(*overrides: str):
    """What ris-train does before anything runs: compose, check the settings, build the model."""
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=list(overrides))
    return cfg, run_settings(cfg).system


def one_line_naming(error: BaseException, key: str) -> bool:
    text = str(error).strip()
    return key.split(".")[-1] in text and (isinstance(error, HydraException) or "\n" not in text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(
        [f"env.{name}" for name in FIELDS]
        + [f"algo.{k}" for k in rules_of(OffPolicyMethod.settings)]
        + [f"trainer.{k}" for k in rules_of(ReplayTrainerSettings)]
    ),
    st.sampled_from(BAD),
)
def test_every_override_is_accepted_whole_or_refused_naming_the_key(key, value):
    """A value is refused at once (Hydra's type check or ours, naming the key), or the run it
    configures is sound: its env steps with finite rewards."""
    try:
        cfg, system = compose_and_check(f"{key}={value}")
    except ValueError as error:
        assert one_line_naming(error, key) and "allowed" in str(error), str(error)
        return
    except (HydraException, OmegaConfBaseException) as error:  # composition: the wrong type or key
        assert key.split(".")[-1] in f"{error} {error.__cause__}", str(error)
        return
    env = RISUAVEnv(system.replace(n_slots=2), batch_size=(2,), seed=0)
    assert torch.isfinite(env.rollout(2)["next", "reward"]).all()


@pytest.mark.parametrize(
    "override, allowed",
    [
        ("trainer.generations=0", "an integer >= 1"),
        ("trainer.batch_size=-4", "an integer >= 1"),
        ("algo.population=1", "0 (no GA) or an integer in [2, 4096]"),
        ("algo.population=-3", "0 (no GA)"),
        ("algo.critic_lr=-0.1", "(0, 1e+30]"),
        ("algo.actor_lr=nan", "[0, 1e+30]"),
        ("algo.gamma=1", "[0, 1)"),
        ("algo.eps_end=0.9", "[0, algo.eps_init"),
        ("algo.schedule=nearest algo=greedy", "one of ready, target"),
        ("algo.heads=3 algo=hppo", "a divisor of algo.embed_dim=16"),
        ("algo.train_devices=[8,3] algo=generalist", "a list [a, b] of integers with 1 <= a <= b <= 4096"),
        ("algo.train_devices=[3,8] algo=hppo", "null unless algo.network=attention and algo.action=candidates"),
        ("env.e_max=-1", "[1e-30, 1e+30]"),
        ("env.n_devices=0", "an integer in [1, 4096]"),
        ("algo.method=nowhere.Method", "the dotted path of an importable class (ModuleNotFoundError"),
        ("algo.method=ris_torchrl.method.learns", "the dotted path of an importable class (it names a function)"),
    ],
)
def test_known_bad_values_are_refused_with_the_range(override, allowed):
    with pytest.raises(ValueError) as info:
        compose_and_check(*override.split(), "algo.eps_init=0.5" if "eps_end" in override else "seed=0")
    assert override.split("=")[0].split(".")[-1] in str(info.value) and allowed in str(info.value)


def test_checks_across_settings_run_at_a_runs_start_not_on_an_evaluation_scenario():
    """A learner trained on drawn device counts (`algo.train_devices`, layouts drawn per episode)
    is evaluated by ris-eval on one fixed layout: the ranges hold there (`check_settings`), and
    only a run's start (`run_settings`) refuses the pair."""
    overrides = ["algo=generalist", "algo.train_devices=[5,8]", "env.resample_layout=false"]
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=overrides)
    check_settings(cfg)
    with pytest.raises(ValueError, match="algo.train_devices=\\[5, 8\\] needs env.resample_layout=true"):
        run_settings(cfg)


@pytest.mark.parametrize(
    "override",
    ["algo.ris_waypoint=maybe algo=greedy", "trainer.generations=2.5", "algo.gamma=abc", "algo=hppo algo.lr=x"],
)
def test_a_value_of_the_wrong_type_is_refused_as_the_config_is_composed(override):
    """The trainer's and the methods' settings dataclasses are their YAMLs' schemas: Hydra refuses
    a value of the wrong type, naming the key."""
    with pytest.raises(HydraException) as info:
        compose_and_check(*override.split())
    key = override.split()[0].split("=")[0]
    assert key in f"{info.value} {info.value.__cause__}"


# --- run files -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished smoke run of ipdqn (checkpoint every generation)."""
    run_dir = tmp_path_factory.mktemp("finished")
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=[*SMOKE, "algo=ipdqn", "trainer.checkpoint_every=1"])
    ris_train.train(cfg, run_dir)
    return run_dir


def test_a_sweep_continues_a_run_written_before_a_model_switch_existed(finished, tmp_path):
    """A finished run whose config.yaml predates a `SystemConfig` field (its line removed) is the
    same job as one with the field at its default: the sweep keeps it instead of refusing it."""
    config = (finished / "config.yaml").read_text()
    assert "  resample_layout: false\n" in config
    (tmp_path / "config.yaml").write_text(config.replace("  resample_layout: false\n", ""))
    (tmp_path / "summary.json").write_text((finished / "summary.json").read_text())
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=[*SMOKE, "algo=ipdqn", "trainer.checkpoint_every=1"])
        changed = compose(
            "config", overrides=[*SMOKE, "algo=ipdqn", "trainer.checkpoint_every=1", "env.resample_layout=true"]
        )
    summary = json.loads((finished / "summary.json").read_text())
    assert ris_train.continue_or_refuse(cfg, tmp_path, in_sweep=True) == (cfg, summary)
    with pytest.raises(RunFileError, match="differs from this job's in env.resample_layout"):
        ris_train.continue_or_refuse(changed, tmp_path, in_sweep=True)


def test_truncated_or_foreign_checkpoint_names_the_file(finished, tmp_path):
    data = (finished / "checkpoint.pt").read_bytes()
    (tmp_path / "checkpoint.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match="checkpoint.pt is not a readable checkpoint"):
        load(tmp_path)
    torch.save({"weights": torch.zeros(3)}, tmp_path / "checkpoint.pt")
    with pytest.raises(RunFileError, match=r"checkpoint.pt is not a ris-train checkpoint \(missing: generation"):
        load(tmp_path)
    with pytest.raises(RunFileError, match="no checkpoint at"):
        load(tmp_path / "nowhere")


def test_nonsense_config_names_the_file(tmp_path):
    (tmp_path / "config.yaml").write_text("env: [unclosed\n")
    with pytest.raises(RunFileError, match="config.yaml is not a readable config"):
        load_config(tmp_path)
    (tmp_path / "config.yaml").write_text("- just\n- a list\n")
    with pytest.raises(RunFileError, match="config.yaml is not a ris-train config"):
        load_config(tmp_path)


def test_ris_eval_on_a_broken_run_exits_2_with_one_line(finished, tmp_path, capsys):
    broken = tmp_path / "run"
    broken.mkdir()
    (broken / "config.yaml").write_text((finished / "config.yaml").read_text())
    (broken / "checkpoint.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(SystemExit) as stop:
        ris_eval([str(broken)])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "checkpoint.pt" in err and "\n" not in err


def test_report_skips_a_cut_summary_and_lists_it(tmp_path, capsys):
    from test_report import write_sweep

    sweep = write_sweep(tmp_path / "sweep")
    cut = sweep / "algo=a,seed=1" / "summary.json"
    cut.write_text(cut.read_text()[:20])
    rows = report([sweep], tmp_path / "out")
    assert {row["algo.name"]: row["n"] for row in rows} == {"b": 2, "a": 2}
    markdown = (tmp_path / "out" / "results.md").read_text()
    assert "Unreadable runs (skipped):" in markdown and "algo=a,seed=1" in markdown
    assert "skipped" in capsys.readouterr().err


# --- diverging training, busy run directories -----------------------------------------------------
def test_diverging_run_stops_naming_generation_and_loss_and_keeps_its_checkpoint(tmp_path):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose(
            "config",
            overrides=[
                *SMOKE,
                "algo=pdqn",
                "algo.critic_lr=1e10",
                "trainer.learning_starts=100",
                "trainer.checkpoint_every=1",
            ],
        )
    with pytest.raises(ris_train.TrainingDiverged, match=r"generation 2: loss_value=nan") as info:
        ris_train.train(cfg, tmp_path)
    assert "keeps generation 1" in str(info.value)
    state = load(tmp_path)
    assert state["generation"] == 1
    assert all(torch.isfinite(v).all() for v in state["agent"]["learner"]["loss"].values())
    assert not (tmp_path / "summary.json").exists()


def test_a_busy_or_finished_run_directory_is_refused(finished, tmp_path):
    with locked(tmp_path):
        with pytest.raises(RunFileError, match="in use by another ris-train"):
            with locked(tmp_path):
                pass
    with locked(tmp_path):  # released: free again
        pass
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        cfg = compose("config", overrides=[*SMOKE, "algo=ipdqn", "trainer.checkpoint_every=1"])
        other = compose("config", overrides=[*SMOKE, "algo=ipdqn"])
    with pytest.raises(RunFileError, match="already holds a run .*: resume="):
        ris_train.continue_or_refuse(cfg, finished, in_sweep=False)
    assert ris_train.continue_or_refuse(cfg, tmp_path, in_sweep=False) == (cfg, None)  # an empty directory is fine
    # in a sweep, the same config continues (a finished run is kept) and another is refused
    summary = json.loads((finished / "summary.json").read_text())
    assert ris_train.continue_or_refuse(cfg, finished, in_sweep=True) == (cfg, summary)
    with pytest.raises(RunFileError, match="differs from this job's in trainer.checkpoint_every"):
        ris_train.continue_or_refuse(other, finished, in_sweep=True)
    (tmp_path / "checkpoint.pt").write_bytes((finished / "checkpoint.pt").read_bytes())
    (tmp_path / "config.yaml").write_text((finished / "config.yaml").read_text())
    resumed, kept = ris_train.continue_or_refuse(cfg, tmp_path, in_sweep=True)  # interrupted: resumes
    assert resumed.resume == str(tmp_path) and kept is None and cfg.resume is None
    assert math.isfinite(summary["aoi"])


def test_a_methods_settings_are_typed_whole_or_refused_naming_the_key():
    """A method receives its settings as its dataclass: every field from the config, no key of
    its ``algo.*`` outside the fields (one line naming it); the trainer's keys the method does not
    read are left out, not refused."""
    from omegaconf import OmegaConf

    from ris_torchrl.schemas import MethodSettings, TrainerSettings
    from ris_torchrl.settings import typed

    node = {"name": "mine", "method": "my_project.Mine", "label": "Mine"}
    assert typed(MethodSettings, OmegaConf.create(node), "algo") == MethodSettings("mine", "my_project.Mine", "Mine")
    with pytest.raises(ValueError, match=r"^algo\.extra is not a setting: allowed the fields of MethodSettings"):
        typed(MethodSettings, OmegaConf.create({**node, "extra": 1}), "algo")
    with pytest.raises(ValueError, match=r"^algo\.label is missing"):
        typed(MethodSettings, OmegaConf.create({"name": "mine", "method": "my_project.Mine"}), "algo")
    cfg, _ = compose_and_check("algo=hppo")
    trainer = typed(TrainerSettings, cfg.trainer, "trainer", strict=False)
    assert trainer.generations == cfg.trainer.generations and not hasattr(trainer, "batch_size")

"""Scenarios named on the command line and the held-out test set, on configs built by hand."""

import re

import pytest
from omegaconf import OmegaConf

from ris_torchrl import scenarios

FIXED = ["env.resample_layout=false", "env.resample_ris=false", "env.layout=uniform"]


def run_config(**test):
    """A run's config: a few env fields, the evaluation protocol and a ``test`` section if given."""
    cfg = {"env": {"n_devices": 10}, "trainer": {"eval_seed": 7, "eval_episodes": 3}, "device": "cpu"}
    return OmegaConf.create({**cfg, **({"test": test} if test else {})})


def test_overrides_merge_in_order_and_leave_the_config_alone():
    """A scenario file, then env.<field> and the evaluation settings, each later one on top."""
    cfg = run_config()
    merged = scenarios.with_overrides(cfg, ["scenario=devices20", "env.e_max=1e-6", "trainer.eval_seed=9"])
    assert (merged.env.n_devices, merged.env.e_max, merged.trainer.eval_seed) == (20, 1e-6, 9)
    assert merged.scenario.name == "devices20" and merged.trainer.eval_episodes == 3
    assert scenarios.with_overrides(cfg, ["env.n_devices=5", "+scenario=devices20"]).env.n_devices == 20
    assert scenarios.with_overrides(cfg, ["+scenario=devices20", "env.n_devices=5"]).env.n_devices == 5
    assert cfg.env.n_devices == 10 and "scenario" not in cfg


@pytest.mark.parametrize(
    "override, message",
    [
        ("env.n_devices", "override 'env.n_devices' is invalid: allowed key=value"),
        ("scenario=nowhere", "scenario='nowhere' is invalid: allowed one of default, devices20, layout1"),
        ("env.no_such_field=1", "override 'env.no_such_field' is invalid: allowed env.<SystemConfig field>"),
        ("algo.lr=1", "override 'algo.lr' is invalid"),
        ("env_n_devices=5", "override 'env_n_devices' is invalid"),
    ],
)
def test_an_override_of_anything_else_is_refused_in_one_line(override, message):
    """Only key=value pairs of env.<field>, trainer.eval_seed, trainer.eval_episodes or scenario=<name>."""
    with pytest.raises(ValueError, match=re.escape(message)) as raised:
        scenarios.with_overrides(run_config(), [override])
    assert "\n" not in str(raised.value)


def test_the_test_set_is_the_held_out_layouts_then_the_scenarios_each_on_a_fixed_layout():
    """layouts=2 from first_layout=1000: layout1000, layout1001, then the named scenarios."""
    cfg = run_config(first_layout=1000, layouts=2, scenarios=["two_ris"])
    held_out = {"layout1000": [*FIXED, "env.layout_seed=1000"], "layout1001": [*FIXED, "env.layout_seed=1001"]}
    assert scenarios.held_out_layouts(cfg) == held_out
    assert scenarios.test_set(cfg) == {**held_out, "two_ris": [*FIXED, "scenario=two_ris"]}
    assert list(scenarios.test_set(cfg)) == ["layout1000", "layout1001", "two_ris"]
    assert scenarios.held_out_layouts(run_config()) == {} and scenarios.test_set(run_config()) == {}


def test_each_test_scenario_is_in_its_part_of_the_test_set():
    """test_parts: the held-out layouts, the suite's scenarios (digits in a name included) and each
    shifted set's instances under that set's name, in the test set's order."""
    cfg = run_config(first_layout=1000, layouts=2, scenarios=["devices20", "layout1"], shifted=["clustered", "mixed"])
    assert scenarios.test_parts(cfg) == {
        "layout1000": scenarios.HELD_OUT,
        "layout1001": scenarios.HELD_OUT,
        "devices20": scenarios.SUITE,
        "layout1": scenarios.SUITE,
        "clustered2000": "clustered",
        "clustered2001": "clustered",
        "mixed3000": "mixed",
        "mixed3001": "mixed",
    }


def test_the_shifted_sets_are_fixed_instances_of_another_deployment():
    """test.shifted: the RIS elsewhere on the held-out layouts (its point drawn from the layout's
    seed, inside the area, its height kept), and clustered and mixed layouts of their own seeds;
    each instance a fixed layout, none without test.shifted."""
    cfg = run_config(first_layout=1000, layouts=2, scenarios=[], shifted=["ris_elsewhere", "clustered", "mixed"])
    cfg.env.update({"x_max": 400.0, "y_max": 300.0, "ris_positions": [[200.0, 200.0, 20.0]]})
    nested = scenarios.shifted_sets(cfg)
    assert {part: list(instances) for part, instances in nested.items()} == {
        "ris_elsewhere": ["ris_elsewhere1000", "ris_elsewhere1001"],
        "clustered": ["clustered2000", "clustered2001"],
        "mixed": ["mixed3000", "mixed3001"],
    }
    sets = {name: overrides for instances in nested.values() for name, overrides in instances.items()}
    assert sets["clustered2001"] == [*FIXED, "env.layout=clustered", "env.layout_seed=2001"]
    assert sets["mixed3000"] == [*FIXED, "env.layout=mixed", "env.layout_seed=3000"]
    placed = [scenarios.with_overrides(cfg, sets[f"ris_elsewhere{seed}"]).env for seed in (1000, 1001)]
    assert [env.layout_seed for env in placed] == [1000, 1001]
    points = [env.ris_positions[0] for env in placed]
    assert all(0 <= x <= 400 and 0 <= y <= 300 and z == 20.0 for x, y, z in points) and points[0] != points[1]
    assert scenarios.shifted_sets(cfg) == nested  # the same instances every time
    assert list(scenarios.test_set(cfg)) == ["layout1000", "layout1001", *sets]  # after the held-out layouts
    assert scenarios.shifted_sets(run_config(first_layout=1000, layouts=2, scenarios=[])) == {}


def test_a_run_trained_on_other_layouts_is_tested_on_the_same_scenarios():
    """Every test scenario is the same system whatever layouts and RISs the run trained on
    (layouts drawn per episode, clustered or of every kind, RISs drawn anywhere)."""
    from ris_torchrl.envs import SystemConfig

    cfg = run_config(first_layout=1000, layouts=2, scenarios=["two_ris"], shifted=["ris_elsewhere", "mixed"])
    cfg.env.ris_positions, cfg.env.x_max, cfg.env.y_max = [[200.0, 200.0, 20.0]], 400.0, 400.0
    trained = OmegaConf.merge(cfg, {"env": {"layout": "varied", "resample_layout": True, "resample_ris": True}})
    for overrides in scenarios.test_set(cfg).values():
        expected = SystemConfig.from_config(scenarios.with_overrides(cfg, overrides).env)
        assert SystemConfig.from_config(scenarios.with_overrides(trained, overrides).env) == expected

"""Device layouts drawn uniform, clustered, mixed or varied: inside the area, reproducible by seed,
and each as clustered as its name says."""

import re

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs.ris_uav import device_layout


def near_neighbour_share(layout: str, n_devices: int = 40) -> float:
    """The share of devices with another device within 5 m, over 500 layouts of 40 devices (two
    clusters of 1 m spread): about 1 when clustered, under 0.05 when uniform (1 - exp(-pi 25 39 /
    400^2) = 0.019), half or a little more when mixed."""
    config = SystemConfig(n_devices=n_devices, layout=layout, clusters=2, cluster_spread=1.0)
    positions = device_layout(config, torch.Generator().manual_seed(0), (500,))
    assert positions.shape == (500, n_devices, 2)
    assert (
        (positions >= 0).all()
        and (positions[..., 0] <= config.x_max).all()
        and (positions[..., 1] <= config.y_max).all()
    )
    distances = torch.cdist(positions, positions) + torch.eye(n_devices) * 1e9
    return (distances.amin(-1) < 5.0).float().mean().item()


def test_clustered_devices_gather_uniform_ones_spread_and_mixed_ones_do_both():
    assert near_neighbour_share("clustered") > 0.99
    assert near_neighbour_share("uniform") < 0.05
    assert 0.45 < near_neighbour_share("mixed") < 0.65


def test_a_varied_layout_is_each_time_one_of_the_three_kinds_drawn_from_the_same_stream():
    """Layout i of ``varied`` equals layout i of exactly one of uniform, clustered and mixed drawn
    by generators of the same seed (the kinds share their draws), each kind about a third of 600."""
    config = SystemConfig(n_devices=40)  # a mixed layout all of one kind: 2^-39, never in 600
    kinds = ("uniform", "clustered", "mixed", "varied")
    drawn = {k: device_layout(config.replace(layout=k), torch.Generator().manual_seed(3), (600,)) for k in kinds}
    same = torch.stack([(drawn[kind] == drawn["varied"]).flatten(-2).all(-1) for kind in kinds[:3]])
    assert torch.equal(same.sum(0), torch.ones(600, dtype=torch.int64))  # one kind each (the kinds differ)
    assert all(0.28 < share < 0.39 for share in same.float().mean(1).tolist())


def test_a_fixed_layout_is_the_same_for_its_seed_and_another_for_another_seed():
    for layout in ("uniform", "clustered", "mixed", "varied"):
        first = RISUAVEnv(SystemConfig(layout=layout, layout_seed=5), batch_size=(2,), seed=0).device_positions
        again = RISUAVEnv(SystemConfig(layout=layout, layout_seed=5), batch_size=(2,), seed=9).device_positions
        other = RISUAVEnv(SystemConfig(layout=layout, layout_seed=6), batch_size=(2,), seed=0).device_positions
        assert torch.equal(first, again) and not torch.equal(first, other), layout


def test_the_uniform_layout_is_the_area_times_the_generators_uniform_draws():
    """The default layout as drawn before layouts had a kind: torch.rand(N, 2) of layout_seed's generator."""
    expected = torch.rand(10, 2, generator=torch.Generator().manual_seed(0)) * torch.tensor([400.0, 400.0])
    assert torch.equal(device_layout(SystemConfig()), expected)


def test_a_resampled_clustered_layout_changes_at_every_reset():
    env = RISUAVEnv(SystemConfig(layout="clustered", resample_layout=True), batch_size=(3,), seed=0)
    env.reset()
    first = env.device_positions.clone()
    env.reset()
    assert not torch.equal(first, env.device_positions)


@pytest.mark.parametrize(
    "field, value, allowed",
    [
        ("layout", "grid", "one of uniform, clustered, mixed, varied"),
        ("clusters", 0, "an integer in [1, 4096]"),
        ("cluster_spread", -1.0, "a number in"),
        ("resample_ris_share", 1.5, "[0, 1] (a chance per episode)"),
        ("one_ris_share", -0.5, "[0, 1] (a chance per episode)"),
    ],
)
def test_a_bad_layout_setting_is_one_line_naming_it(field, value, allowed):
    with pytest.raises(ValueError, match=re.escape(f"SystemConfig.{field}={value!r} is invalid: allowed {allowed}")):
        SystemConfig(**{field: value})

"""The evaluation protocol's summary, on a rollout built by hand."""

import math

import pytest
import torch
from tensordict import TensorDict

from ris_torchrl.evaluation import episode_summary


def test_episode_summary_of_a_hand_built_rollout():
    """Two episodes of three slots: every figure is the per-episode mean (or sum, for the totals,
    the clipped moves and the return), then its mean, std and standard error over the episodes."""
    aoi = torch.tensor([[1.0, 2.0, 3.0], [2.0, 2.0, 5.0]])
    energy = torch.tensor([[100.0, 200.0, 300.0], [150.0, 150.0, 150.0]])
    uploaded = torch.tensor([[True, False, True], [False, False, False]])
    clipped = torch.tensor([[False, True, True], [False, False, True]])
    reward = torch.tensor([[-1.0, -2.0, -3.0], [-4.0, -5.0, -6.0]])
    rollout = TensorDict(
        {"next": {"aoi_mean": aoi, "uav_energy": energy, "uploaded": uploaded, "clipped": clipped,
                  "reward": reward[..., None]}},
        batch_size=[2, 3],
    )  # fmt: skip
    summary = episode_summary(rollout)
    expected = {
        "aoi": (2.0, 3.0),
        "energy_per_slot": (200.0, 150.0),
        "energy_total": (600.0, 450.0),
        "upload_rate": (2 / 3, 0.0),
        "clipped": (2.0, 1.0),
        "return": (-6.0, -15.0),
    }
    assert summary["episodes"] == 2
    for name, (first, second) in expected.items():
        std = abs(first - second) / math.sqrt(2)
        assert summary[name] == pytest.approx((first + second) / 2), name
        assert summary[f"{name}_std"] == pytest.approx(std), name
        assert summary[f"{name}_sem"] == pytest.approx(std / math.sqrt(2)), name


def test_trajectory_csv_of_a_hand_built_rollout(tmp_path, monkeypatch):
    """trajectory.csv: slot 0 the start (device -1, no upload), then per slot the UAV position
    after the move, the scheduled device with its position and whether it uploaded."""
    import csv

    from ris_torchrl import evaluation
    from ris_torchrl.envs import RISUAVEnv, SystemConfig
    from ris_torchrl.evaluation import save_trajectory

    env = RISUAVEnv(SystemConfig(n_devices=2, device_positions=[[10.0, 20.0], [300.0, 40.0]]), batch_size=(2,))
    env.device_positions[1] = torch.tensor([[50.0, 50.0], [60.0, 60.0]])  # episode 1's layout: not drawn
    start = torch.tensor([[[0.0, 0.0], [5.0, 5.0], [9.0, 7.0]], [[1.0, 1.0]] * 3])
    after = torch.tensor([[[5.0, 5.0], [9.0, 7.0], [29.0, 27.0]], [[2.0, 2.0]] * 3])
    rollout = TensorDict(
        {"uav_position": start, "action": {"discrete": torch.tensor([[1, 0, 0], [1, 1, 1]])},
         "next": {"uav_position": after, "uploaded": torch.tensor([[False, True, True], [True] * 3])}},
        batch_size=[2, 3],
    )  # fmt: skip
    drawn = {}
    monkeypatch.setattr(evaluation, "plot_trajectory", lambda path, devices, *a, **k: drawn.update(devices=devices))
    save_trajectory(rollout, env, tmp_path / "new" / "run" / "trajectory.png", title="test")  # its folders made
    assert torch.equal(drawn["devices"], env.device_positions[0])  # episode 0's own layout
    with (tmp_path / "new" / "run" / "trajectory.csv").open() as stream:
        rows = list(csv.reader(stream))
    assert rows == [
        ["slot", "x", "y", "device", "device_x", "device_y", "uploaded"],
        ["0", "0.0", "0.0", "-1", "", "", "0"],
        ["1", "5.0", "5.0", "1", "300.0", "40.0", "0"],
        ["2", "9.0", "7.0", "0", "10.0", "20.0", "1"],
        ["3", "29.0", "27.0", "0", "10.0", "20.0", "1"],
    ]


def test_one_episode_has_no_spread():
    """A single episode: the mean is its value, the standard deviation and error are 0 (not NaN)."""
    rollout = TensorDict(
        {"next": {"aoi_mean": torch.tensor([[2.0, 4.0]]), "uav_energy": torch.tensor([[10.0, 30.0]]),
                  "uploaded": torch.tensor([[True, False]]), "clipped": torch.tensor([[False, False]]),
                  "reward": torch.tensor([[[-1.0], [-3.0]]])}},
        batch_size=[1, 2],
    )  # fmt: skip
    summary = episode_summary(rollout)
    assert summary["aoi"] == 3.0 and summary["return"] == -4.0
    assert all(summary[f"{name}_{kind}"] == 0.0 for name in ("aoi", "return") for kind in ("std", "sem"))

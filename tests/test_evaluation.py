"""The evaluation protocol: its summary and trajectory files on rollouts built by hand, and `evaluate`'s episodes."""

import math

import pytest
import torch
from tensordict import TensorDict

from ris_torchrl.evaluation import episode_summary


@pytest.mark.parametrize("nested", [False, True], ids=["episodes", "episodes_by_1"])
def test_episode_summary_of_a_hand_built_rollout(nested):
    """Two episodes of three slots: every figure is the per-episode mean (or sum, for the totals,
    the clipped moves and the return), then its mean, std and standard error over the episodes;
    the same as a (2, 1) batch of episodes (every dimension but the last is an episode's)."""
    aoi = torch.tensor([[1.0, 2.0, 3.0], [2.0, 2.0, 5.0]])
    energy = torch.tensor([[100.0, 200.0, 300.0], [150.0, 150.0, 150.0]])
    uploaded = torch.tensor([[True, False, True], [False, False, False]])
    clipped = torch.tensor([[False, True, True], [False, False, True]])
    reward = torch.tensor([[-1.0, -2.0, -3.0], [-4.0, -5.0, -6.0]])
    rollout = TensorDict(
        {
            "next": {
                "aoi_mean": aoi,
                "uav_energy": energy,
                "uploaded": uploaded,
                "clipped": clipped,
                "reward": reward[..., None],
            }
        },
        batch_size=[2, 3],
    )
    summary = episode_summary(rollout.unsqueeze(1) if nested else rollout)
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
        {
            "uav_position": start,
            "action": {"discrete": torch.tensor([[1, 0, 0], [1, 1, 1]])},
            "next": {"uav_position": after, "uploaded": torch.tensor([[False, True, True], [True] * 3])},
        },
        batch_size=[2, 3],
    )
    drawn = {}
    monkeypatch.setattr(
        evaluation, "plot_trajectory", lambda path, devices, *a, **k: drawn.update(devices=devices, **k)
    )
    save_trajectory(rollout, env, tmp_path / "new" / "run" / "trajectory.png", title="test")  # its folders made
    save_trajectory(rollout, env, tmp_path / "new" / "run" / "trajectory.png", title="test")  # and written over
    assert torch.equal(drawn["devices"], env.device_positions[0])  # episode 0's own layout
    assert torch.equal(drawn["ris"], torch.tensor([[200.0, 200.0, 20.0]]))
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
        {
            "next": {
                "aoi_mean": torch.tensor([[2.0, 4.0]]),
                "uav_energy": torch.tensor([[10.0, 30.0]]),
                "uploaded": torch.tensor([[True, False]]),
                "clipped": torch.tensor([[False, False]]),
                "reward": torch.tensor([[[-1.0], [-3.0]]]),
            }
        },
        batch_size=[1, 2],
    )
    summary = episode_summary(rollout)
    assert summary["aoi"] == 3.0 and summary["return"] == -4.0
    assert all(summary[f"{name}_{kind}"] == 0.0 for name in ("aoi", "return") for kind in ("std", "sem"))


class Bar:
    """A stand-in for tqdm that records its settings and every update."""

    made = []

    def __init__(self, total, desc, disable, dynamic_ncols):
        self.total, self.desc, self.disable, self.dynamic_ncols = total, desc, disable, dynamic_ncols
        self.n, self.updates = 0, []
        Bar.made.append(self)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def update(self, n):
        self.n += n
        self.updates.append(n)


@pytest.mark.parametrize("progress", [None, "Greedy"])
def test_evaluate_rolls_whole_episodes_deterministically_without_gradients(progress, monkeypatch):
    """One batch of ``episodes`` env episodes from the seed's starts, the policy called in
    deterministic exploration without autograd; the progress bar (off without a title) ends full."""
    from torchrl.envs.utils import ExplorationType, exploration_type

    from ris_torchrl import evaluation
    from ris_torchrl.envs import RISUAVEnv, SystemConfig
    from ris_torchrl.policies import FixedPolicy

    seen = []

    class Recording(FixedPolicy):
        def forward(self, tensordict):
            seen.append((exploration_type(), torch.is_grad_enabled()))
            return super().forward(tensordict)

    Bar.made.clear()
    monkeypatch.setattr(evaluation, "tqdm", Bar)
    config = SystemConfig(n_slots=5, random_start=True)
    summary, rollout, env = evaluation.evaluate(Recording, config, episodes=3, seed=4, progress=progress)
    assert rollout.shape == (3, 5) and env.batch_size == (3,) and summary["episodes"] == 3
    assert seen == [(ExplorationType.DETERMINISTIC, False)] * 5
    starts = RISUAVEnv(config, batch_size=(3,), seed=4).reset()["uav_position"]
    assert torch.equal(rollout["uav_position"][:, 0], starts)
    [bar] = Bar.made
    assert (bar.total, bar.desc, bar.disable, bar.updates) == (5, progress, progress is None, [1, 1, 1, 1, 1])
    assert bar.dynamic_ncols  # as wide as the terminal


def test_trajectory_figure_draws_episode_0s_own_riss(tmp_path, monkeypatch):
    """With the RISs drawn per episode (env.resample_ris), the figure shows episode 0's pair."""
    from ris_torchrl import evaluation
    from ris_torchrl.envs import RISUAVEnv, SystemConfig

    env = RISUAVEnv(SystemConfig(n_devices=2, resample_ris=True, ris_positions=[[0.0, 0.0, 20.0]] * 2), batch_size=(2,))
    env.ris_positions = torch.tensor([[[1.0, 2.0, 20.0], [3.0, 4.0, 20.0]], [[5.0, 6.0, 20.0], [7.0, 8.0, 20.0]]])
    rollout = TensorDict(
        {
            "uav_position": torch.zeros(2, 1, 2),
            "action": {"discrete": torch.zeros(2, 1, dtype=torch.long)},
            "next": {"uav_position": torch.zeros(2, 1, 2), "uploaded": torch.zeros(2, 1, dtype=torch.bool)},
        },
        batch_size=[2, 1],
    )
    drawn = {}
    monkeypatch.setattr(evaluation, "plot_trajectory", lambda *a, **k: drawn.update(k))
    evaluation.save_trajectory(rollout, env, tmp_path / "trajectory.png", title="test")
    assert drawn["ris"].tolist() == [[1.0, 2.0, 20.0], [3.0, 4.0, 20.0]]

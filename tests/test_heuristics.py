"""Heuristic policies write their moves in the env's move frame; the rule actor of ``algo=dqn``."""

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.policies import FixedPolicy, GreedyPolicy, RandomPolicy, TowardDeviceRule


@pytest.mark.parametrize(
    "make_policy", [GreedyPolicy, FixedPolicy, lambda env: RandomPolicy(env, seed=3)], ids=["greedy", "fixed", "random"]
)
def test_same_flight_in_both_move_frames(make_policy):
    def fly(frame):
        env = RISUAVEnv(SystemConfig(move_frame=frame, n_slots=30), batch_size=(4,), seed=7)
        return env.rollout(30, make_policy(env))

    toward, absolute = fly("toward"), fly("absolute")
    assert torch.allclose(toward["next", "uav_position"], absolute["next", "uav_position"], atol=1e-4)
    assert torch.equal(toward["action", "discrete"], absolute["action", "discrete"])
    assert not torch.allclose(toward["action", "params"], absolute["action", "params"])


def test_toward_device_rule_flies_to_each_device_and_charges_when_it_can_upload():
    env = RISUAVEnv(SystemConfig(move_frame="absolute"), batch_size=(2,), seed=0)
    rule = TowardDeviceRule(env)
    position = torch.tensor([[0.0, 0.0], [200.0, 200.0]])
    full = torch.full((2, 10), env.config.e_max)
    blocks = rule(position, full).view(2, 10, 3)
    expected = (env.device_positions - position[:, None]).clamp(-20.0, 20.0)
    assert torch.allclose(blocks[..., :2], expected)
    assert ((blocks[..., 2] >= 0) & (blocks[..., 2] <= 1)).all()
    # an empty buffer cannot upload: the rule charges for the whole slot
    assert torch.equal(rule(position, torch.zeros(2, 10)).view(2, 10, 3)[..., 2], torch.ones(2, 10))
    toward = TowardDeviceRule(RISUAVEnv(SystemConfig(), batch_size=(2,), seed=0))
    assert torch.equal(toward(position, full).view(2, 10, 3)[..., :2], torch.zeros(2, 10, 2))


def test_toward_device_rule_needs_a_fixed_layout():
    with pytest.raises(ValueError, match="resample_layout"):
        TowardDeviceRule(RISUAVEnv(SystemConfig(resample_layout=True), batch_size=(2,), seed=0))

"""Heuristic policies write their moves in the env's move frame; the rule actor of ``algo=dqn``."""

import pytest
import torch
from tensordict import TensorDict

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
    for switch in ("resample_layout", "resample_ris"):
        with pytest.raises(ValueError, match=f"{switch}=False"):
            TowardDeviceRule(RISUAVEnv(SystemConfig(**{switch: True}), batch_size=(2,), seed=0))


def greedy_rollout(**switches):
    env = RISUAVEnv(SystemConfig(move_frame="absolute", n_slots=60), batch_size=(8,), seed=3)
    rollout = env.rollout(60, GreedyPolicy(env, **switches))
    scheduled = rollout["action", "discrete"].long()
    move = (
        rollout["action", "params"]
        .view(*scheduled.shape, 10, 3)
        .gather(-2, scheduled[..., None, None].expand(*scheduled.shape, 1, 3))[..., 0, :2]
    )
    to_each = (env.device_positions[:, None] - rollout["uav_position"][..., None, :]).clamp(-20.0, 20.0)
    return scheduled, move, to_each


def test_greedy_without_ris_waypoint_flies_toward_a_device_and_with_it_also_to_the_ris():
    _, move, to_each = greedy_rollout(ris_waypoint=False)
    assert (move[..., None, :] - to_each).abs().amax(-1).amin(-1).max() < 1e-4
    _, move, to_each = greedy_rollout()
    assert (move[..., None, :] - to_each).abs().amax(-1).amin(-1).max() > 1.0  # some moves head for a RIS


def test_greedy_schedule_target_schedules_the_device_it_flies_to():
    scheduled, move, to_each = greedy_rollout(ris_waypoint=False, schedule="target")
    toward_scheduled = to_each.gather(-2, scheduled[..., None, None].expand(*scheduled.shape, 1, 2))[..., 0, :]
    assert torch.allclose(move, toward_scheduled, atol=1e-4)
    scheduled, move, to_each = greedy_rollout(ris_waypoint=False)
    toward_scheduled = to_each.gather(-2, scheduled[..., None, None].expand(*scheduled.shape, 1, 2))[..., 0, :]
    assert not torch.allclose(move, toward_scheduled, atol=1e-4)  # by default it uploads on the way


def test_greedy_refuses_an_unknown_schedule():
    with pytest.raises(ValueError, match="schedule='nearest' is invalid: allowed one of ready, target"):
        GreedyPolicy(RISUAVEnv(SystemConfig(), batch_size=(1,), seed=0), schedule="nearest")


@pytest.mark.parametrize("schedule", ["ready", "target"])
def test_greedy_and_its_candidates_act_per_env_in_any_batch_shape(schedule):
    """A (2, 3) batch acts as the same six states flattened, each env on its own: env 1 has empty
    buffers (no device ready) and targets its oldest device whatever the other envs hold."""
    from ris_torchrl.policies import GreedyCandidates

    cfg = SystemConfig()
    generator = torch.Generator().manual_seed(3)
    state = {
        "uav_position": torch.rand(6, 2, generator=generator) * 400.0,
        "aoi": torch.randint(1, 60, (6, cfg.n_devices), generator=generator).float(),
        "energy": torch.full((6, cfg.n_devices), cfg.e_max),
    }
    state["energy"][1] = 0.0
    flat_env, env = RISUAVEnv(cfg, batch_size=(6,)), RISUAVEnv(cfg, batch_size=(2, 3))
    flat = GreedyPolicy(flat_env, schedule=schedule)(TensorDict(state, batch_size=[6]))
    shaped = GreedyPolicy(env, schedule=schedule)(TensorDict(state, batch_size=[6]).reshape(2, 3))
    for key in (("action", "discrete"), ("action", "params")):
        assert torch.equal(shaped[key].flatten(0, 1), flat[key])
    if schedule == "target":
        assert flat["action", "discrete"][1] == state["aoi"][1].argmax()
    flat_candidates = GreedyCandidates(flat_env)(TensorDict(state, batch_size=[6]))
    candidates = GreedyCandidates(env)(TensorDict(state, batch_size=[6]).reshape(2, 3))
    for got, expected in zip(candidates, flat_candidates):
        assert torch.equal(got.flatten(0, 1), expected)

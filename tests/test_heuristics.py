"""Heuristic policies write their moves in the env's move frame; the rule actor of ``algo=dqn``;
Greedy's rules, its candidates' and the rule actor's on states built by hand."""

import math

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


# --- each rule on a state built by hand: one system, absolute moves, the RIS and devices placed ---
FAR_RIS = [[400.0, 400.0, 20.0]]  # serves every device below, and is never nearer than the target


def hand_state(devices, ris, position, aoi, energy, **config):
    """An env whose ``devices`` (x, y) and ``ris`` (x, y, z) are placed by hand, and a state of it."""
    cfg = SystemConfig(
        move_frame="absolute", n_devices=len(devices), device_positions=devices, ris_positions=ris, **config
    )
    state = {"uav_position": [position], "aoi": [aoi], "energy": [energy]}
    return RISUAVEnv(cfg, batch_size=(1,)), TensorDict({k: torch.tensor(v) for k, v in state.items()}, [1])


def tau_by_hand(uav, device, ris=FAR_RIS[0], margin=2.0):
    """margin Z_min / R of a device at ``device`` (x, y) to a UAV above ``uav`` (x, y), from the mean
    channel: path loss of the direct link plus the M reflections of ``ris`` in phase."""
    cfg = SystemConfig()
    uav, device = [*uav, cfg.h_u], [*device, 0.0]
    reflected = cfg.alpha_0 * math.dist(uav, ris) ** -cfg.k2 * cfg.alpha_0 * math.dist(device, ris) ** -cfg.k3
    amplitude = math.sqrt(cfg.alpha_0 * math.dist(uav, device) ** -cfg.k1) + cfg.m_r * cfg.m_c * math.sqrt(reflected)
    return margin * cfg.z_min / (cfg.bandwidth * math.log2(1 + cfg.p_d * amplitude**2 / cfg.sigma2))


def act(policy, state):
    """The scheduled device and every device's block (a_x, a_y, delta) of the policy's action."""
    out = policy(state.clone())
    return out["action", "discrete"].item(), out["action", "params"].view(-1, 3).tolist()


def test_greedy_flies_to_the_serving_ris_when_it_is_nearer_than_the_target():
    """The RIS 10 m away, the device 50 m beyond it, which can upload from above the RIS: 10 m to the RIS."""
    env, state = hand_state([[150.0, 0.0]], [[110.0, 0.0, 20.0]], [100.0, 0.0], [5.0], [2e-6])
    _, [(ax, ay, _)] = act(GreedyPolicy(env), state)
    assert (ax, ay) == (10.0, 0.0)


def test_greedy_flies_to_the_target_when_it_is_nearer_than_the_ris():
    """The device 15 m ahead, its RIS 40 m behind: 15 m on toward the device, not back to the RIS."""
    env, state = hand_state([[115.0, 0.0]], [[60.0, 0.0, 20.0]], [100.0, 0.0], [5.0], [2e-6])
    _, [(ax, ay, _)] = act(GreedyPolicy(env), state)
    assert (ax, ay) == (15.0, 0.0)


def test_greedy_skips_a_ris_the_target_cannot_upload_from():
    """The RIS 10 m behind, the device 280 m ahead and 290 m from the RIS: a_max on toward the device."""
    env, state = hand_state([[390.0, 200.0]], [[100.0, 200.0, 20.0]], [110.0, 200.0], [5.0], [2e-6])
    assert tau_by_hand([100.0, 200.0], [390.0, 200.0], ris=[100.0, 200.0, 20.0]) > 1.0  # none from the RIS
    _, [(ax, ay, _)] = act(GreedyPolicy(env), state)
    assert (ax, ay) == (20.0, 0.0)


@pytest.mark.parametrize("switch", [{"ris_waypoint": False}, {"phase": "off"}], ids=["no_waypoint", "phase_off"])
def test_greedy_flies_to_the_device_without_the_ris_waypoint_or_without_a_ris(switch):
    """The nearer-RIS state of above: a_max straight on toward the device."""
    waypoint = switch.get("ris_waypoint", True)
    config = {"phase": switch["phase"]} if "phase" in switch else {}
    env, state = hand_state([[150.0, 0.0]], [[110.0, 0.0, 20.0]], [100.0, 0.0], [5.0], [2e-6], **config)
    _, [(ax, ay, _)] = act(GreedyPolicy(env, ris_waypoint=waypoint), state)
    assert (ax, ay) == (20.0, 0.0)


def test_greedy_targets_the_oldest_device_that_can_upload_from_above_it():
    """Device 0 the oldest with an empty buffer, device 1 of AoI 1 full: toward device 1 (up and left)."""
    env, state = hand_state([[300.0, 0.0], [0.0, 300.0]], FAR_RIS, [150.0, 150.0], [9.0, 1.0], [0.0, 2e-6])
    _, blocks = act(GreedyPolicy(env, schedule="target"), state)
    assert blocks[1][:2] == [-20.0, 20.0]


@pytest.mark.parametrize("schedule", ["ready", "target"])
def test_greedy_with_no_device_ready_targets_the_oldest_and_charges_the_whole_slot(schedule):
    """Empty buffers: toward device 1, the oldest, scheduled with delta = t_d."""
    env, state = hand_state([[300.0, 0.0], [0.0, 300.0]], FAR_RIS, [150.0, 150.0], [1.0, 9.0], [0.0, 0.0])
    assert act(GreedyPolicy(env, schedule=schedule), state) == (1, [[0.0, 0.0, 0.0], [-20.0, 20.0, 1.0]])


def test_greedy_schedules_the_oldest_device_that_can_upload_from_the_new_position():
    """Target device 1 (AoI 9) 70 m ahead; after 20 m device 0, 15 m away, can upload and device 1
    cannot (its upload outlasts the slot): device 0 scheduled, charging the slot minus its upload time."""
    env, state = hand_state([[105.0, 0.0], [170.0, 0.0]], FAR_RIS, [100.0, 0.0], [2.0, 9.0], [2e-6, 2e-6])
    device, blocks = act(GreedyPolicy(env), state)
    assert 1.0 < tau_by_hand([120.0, 0.0], [170.0, 0.0]) < 2.0  # past t_d, within the buffer's 2 uJ
    assert device == 0 and blocks[1] == [0.0, 0.0, 0.0]
    assert blocks[0] == pytest.approx([20.0, 0.0, 1.0 - tau_by_hand([120.0, 0.0], [105.0, 0.0])], abs=1e-5)


def test_greedy_schedule_target_schedules_the_target_and_charges_if_it_cannot_upload():
    """The same state with schedule=target: device 1, out of reach, charges the whole slot; from 10 m
    short of it, it lands above it and charges the slot minus its upload time."""
    env, state = hand_state([[105.0, 0.0], [170.0, 0.0]], FAR_RIS, [100.0, 0.0], [2.0, 9.0], [2e-6, 2e-6])
    greedy = GreedyPolicy(env, schedule="target")
    assert act(greedy, state) == (1, [[0.0, 0.0, 0.0], [20.0, 0.0, 1.0]])
    state["uav_position"] = torch.tensor([[160.0, 0.0]])
    device, blocks = act(greedy, state)
    assert device == 1 and blocks[1] == pytest.approx([10.0, 0.0, 1.0 - tau_by_hand([170.0, 0.0], [170.0, 0.0])])


def test_greedy_schedules_only_a_device_whose_buffer_holds_the_upload_energy():
    """Device 0 (AoI 9) below the UAV holds half the energy tau P_D of its upload, device 1 (AoI 2)
    10 m away twice its own: device 1 is the target, flown to and scheduled."""
    tau_0, tau_1 = tau_by_hand([100.0, 0.0], [100.0, 0.0]), tau_by_hand([100.0, 0.0], [110.0, 0.0])
    energy = [0.5 * tau_0 * 1e-6, 2.0 * tau_1 * 1e-6]  # P_D = 1 uW
    env, state = hand_state([[100.0, 0.0], [110.0, 0.0]], FAR_RIS, [100.0, 0.0], [9.0, 2.0], energy)
    device, blocks = act(GreedyPolicy(env), state)
    assert device == 1 and blocks[1] == pytest.approx([10.0, 0.0, 1.0 - tau_by_hand([110.0, 0.0], [110.0, 0.0])])


def test_greedy_refuses_a_margin_below_one():
    """margin < 1 would plan on uploads shorter than Z_min takes."""
    env = RISUAVEnv(SystemConfig(), batch_size=(1,), seed=0)
    with pytest.raises(ValueError, match="margin=0.5 is invalid: allowed >= 1"):
        GreedyPolicy(env, margin=0.5)
    assert GreedyPolicy(env, margin=1.0).margin == 1.0


def test_candidates_of_a_hand_built_state():
    """Device 0 10 m ahead (AoI 2), device 1 200 m ahead (AoI 9): Greedy flies 20 m toward 1 and
    schedules 0; candidate 1 + n flies toward n and schedules it (device 1, out of reach, charges the
    whole slot); the last is Greedy's with a whole-slot charge."""
    from ris_torchrl.policies import GreedyCandidates

    env, state = hand_state([[110.0, 0.0], [300.0, 0.0]], FAR_RIS, [100.0, 0.0], [2.0, 9.0], [2e-6, 2e-6])
    candidates = GreedyCandidates(env)
    discrete, params = candidates(state)
    greedy_delta = 1.0 - tau_by_hand([120.0, 0.0], [110.0, 0.0])
    above_0 = 1.0 - tau_by_hand([110.0, 0.0], [110.0, 0.0])
    assert candidates.size == 4 and discrete.tolist() == [[0, 0, 1, 0]]
    expected = [
        [[20.0, 0.0, greedy_delta], [0.0, 0.0, 0.0]],
        [[10.0, 0.0, above_0], [0.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [20.0, 0.0, 1.0]],
        [[20.0, 0.0, 1.0], [0.0, 0.0, 0.0]],
    ]
    assert params.view(4, 2, 3).tolist() == [[pytest.approx(b, abs=1e-5) for b in c] for c in expected]


def test_toward_device_rule_charges_the_slot_minus_the_upload_time_after_the_move():
    """Device 0 10 m away (reached: delta = t_d - its upload time from above it), device 1 200 m
    away (out of reach: the whole slot); an empty buffer charges the whole slot."""
    env, _ = hand_state([[110.0, 0.0], [300.0, 0.0]], FAR_RIS, [100.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    rule = TowardDeviceRule(env)
    blocks = rule(torch.tensor([100.0, 0.0]), torch.full((2,), 2e-6)).view(2, 3).tolist()
    above_0 = 1.0 - tau_by_hand([110.0, 0.0], [110.0, 0.0])
    assert blocks == [pytest.approx([10.0, 0.0, above_0], abs=1e-5), [20.0, 0.0, 1.0]]
    assert rule(torch.tensor([100.0, 0.0]), torch.zeros(2)).view(2, 3)[:, 2].tolist() == [1.0, 1.0]


@pytest.mark.parametrize("per_env", [False, True])
def test_each_devices_own_upload_time_is_the_diagonal_of_the_whole_table(per_env):
    """own_upload_time evaluates device n at its own points only: the same numbers, bit for bit,
    as the (P, N) table of every device at every point, read at device n's column."""
    from ris_torchrl.policies.heuristics import own_upload_time, upload_time

    config = SystemConfig(ris_positions=[[50.0, 50.0, 10.0], [150.0, 150.0, 10.0]])
    generator = torch.Generator().manual_seed(0)
    devices = torch.rand(4, config.n_devices, 2, generator=generator) * 200.0
    ris = torch.tensor(config.ris_positions)
    if per_env:  # each system its own RISs, as with env.resample_ris
        ris = ris + torch.rand(4, 1, 1, generator=generator) * 20.0
    points = torch.rand(4, config.n_devices, 3, 2, generator=generator) * 200.0  # 3 points per device
    own = own_upload_time(config, devices, ris, points, 2.0)
    assert own.shape == (4, config.n_devices, 3)
    for k in range(3):
        table = upload_time(config, devices, ris, points[:, :, k], 2.0)  # (4, P = N, N)
        assert torch.equal(own[..., k], table.diagonal(dim1=-2, dim2=-1))

"""RISUAVEnv: specs, seeding, partial resets and the slot rules of docs/system-model.md on hand-built cases."""

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs.energy import propulsion_power

DEVICES = [[10.0, 0.0], [300.0, 300.0]]


def small_config(**changes):
    """Two devices, absolute moves, whole-window upload energy (each switch is tested on its own)."""
    base = dict(
        n_devices=2,
        device_positions=DEVICES,
        n_slots=5,
        e_max=1e-6,
        z_min=1e5,
        omega=10.0,
        move_frame="absolute",
        energy_accounting="corrected",
    )
    return SystemConfig(**{**base, **changes})


def hand_env(gain, **changes):
    """An env whose effective gains G_n are the given constants (the channel draw is bypassed)."""
    env = RISUAVEnv(small_config(**changes), seed=0)
    env._gains = lambda position, scheduled: torch.as_tensor(gain, dtype=torch.float32)
    return env


def act(env, state, device, a_x=0.0, a_y=0.0, delta=0.0):
    params = torch.zeros(3 * env.config.n_devices)
    params[3 * device : 3 * device + 3] = torch.tensor([a_x, a_y, delta])
    state["action", "discrete"] = torch.tensor(device)
    state["action", "params"] = params
    return env.step(state)["next"]


# SNR 1: 1 bit/s/Hz, 5e5 bits in 0.5 s; harvests 0.5 * 0.7 * 1e-7 = 3.5e-8 J in 0.5 s
STRONG = 1.0 * 1e-13 / 1e-6
WEAK = 0.01 * 1e-13 / 1e-6


@pytest.mark.parametrize("batch_size", [(), (8,)])
def test_specs(batch_size):
    check_env_specs(RISUAVEnv(batch_size=batch_size, seed=0))


def test_action_layout():
    env = RISUAVEnv(batch_size=(4,), seed=0)
    assert env.action_keys == [("action", "discrete"), ("action", "params")]
    params = env.action_spec["action", "params"]
    assert params.shape == (4, 30)
    # the default toward frame: offsets in [-2 a_max, 2 a_max] (test_toward_frame_... checks the moves)
    assert torch.equal(params.space.low[0, 3:6], torch.tensor([-40.0, -40.0, 0.0]))
    assert torch.equal(params.space.high[0, 27:30], torch.tensor([40.0, 40.0, 1.0]))
    absolute = RISUAVEnv(SystemConfig(move_frame="absolute"), batch_size=(4,), seed=0).action_spec
    assert torch.equal(absolute["action", "params"].space.high[0, 27:30], torch.tensor([20.0, 20.0, 1.0]))
    assert env.observation_spec["observation"].shape == (4, 42)  # Eq. (23) plus 10 device offsets
    paper = RISUAVEnv(SystemConfig(observe_offsets=False), batch_size=(4,), seed=0)
    assert paper.observation_spec["observation"].shape == (4, 22)


def test_same_seed_same_trajectory_and_other_seed_differs():
    def run(seed):
        env = RISUAVEnv(batch_size=(3,), seed=seed)
        torch.manual_seed(123)  # the random actions come from the global generator
        return env.rollout(20)

    a, b, c = run(5), run(5), run(6)
    assert torch.equal(a["next", "reward"], b["next", "reward"])
    assert torch.equal(a["next", "energy"], b["next", "energy"])
    assert not torch.equal(a["next", "energy"], c["next", "energy"])  # harvest depends on fading


def test_truncation_after_n_slots():
    env = RISUAVEnv(small_config(), batch_size=(2,), seed=0)
    rollout = env.rollout(100, break_when_any_done=True)
    assert rollout.shape == (2, 5)
    assert rollout["next", "truncated"][:, -1].all() and not rollout["next", "truncated"][:, :-1].any()
    assert not rollout["next", "terminated"].any()


def test_upload_with_energy_and_rate_resets_aoi_and_spends_energy():
    env = hand_env([STRONG, WEAK])
    state = env.reset()
    state["aoi"] = torch.tensor([4.0, 7.0])
    out = act(env, state, device=0, delta=0.5)
    harvested = 0.5 * 0.7 * 1.0 * torch.tensor([STRONG, WEAK])
    assert out["uploaded"].item()
    assert torch.equal(out["aoi"], torch.tensor([1.0, 8.0]))
    expected = (torch.tensor(1e-6) + harvested).clamp_max(1e-6) - torch.tensor([0.5e-6, 0.0])
    assert torch.allclose(out["energy"], expected, rtol=1e-6)


def test_upload_without_enough_energy_fails_and_keeps_energy():
    env = hand_env([STRONG, WEAK], e_init=0.1)  # 1e-7 J, an upload of 0.5 s needs 5e-7 J
    state = env.reset()
    out = act(env, state, device=0, delta=0.5)
    harvested = 0.5 * 0.7 * STRONG
    assert not out["uploaded"].item()
    assert out["aoi"][0].item() == 2.0
    assert out["energy"][0].item() == pytest.approx(1e-7 + harvested, rel=1e-6)


def test_upload_without_enough_rate_spends_energy_but_ages():
    env = hand_env([WEAK, WEAK])
    state = env.reset()
    out = act(env, state, device=1, delta=0.5)
    assert not out["uploaded"].item()
    assert torch.equal(out["aoi"], torch.tensor([2.0, 2.0]))
    # the buffer is capped at E_max before the upload spends (t_d - delta) P_D = 5e-7 J
    assert out["energy"][1].item() == pytest.approx(1e-6 - 5e-7, rel=1e-5)
    assert out["energy"][0].item() == pytest.approx(1e-6, rel=1e-6)


def test_packet_accounting_spends_only_the_packet_and_a_failed_attempt_the_window():
    env = hand_env([STRONG, WEAK], energy_accounting="packet")
    state = env.reset()
    out = act(env, state, device=0, delta=0.5)
    # SNR 1: 1e6 bit/s, so the 1e5-bit packet takes 0.1 s at P_D = 1e-6 W: 1e-7 J
    assert out["uploaded"].item()
    assert out["energy"][0].item() == pytest.approx(1e-6 - 1e-7, rel=1e-5)
    failed = act(env, env.reset(), device=1, delta=0.5)
    assert not failed["uploaded"].item()
    assert failed["energy"][1].item() == pytest.approx(1e-6 - 5e-7, rel=1e-5)


def test_packet_accounting_without_a_link_and_without_a_threshold_stays_finite():
    env = hand_env([0.0, 0.0], energy_accounting="packet", z_min=0.0)  # rate 0, Z_min 0: 0 / 0
    out = act(env, env.reset(), device=0, delta=0.5)
    assert out["uploaded"].item() and torch.isfinite(out["energy"]).all()
    assert out["energy"][0].item() == pytest.approx(1e-6)  # an empty packet costs nothing


def test_toward_frame_moves_relative_to_the_scheduled_device():
    env = hand_env([WEAK, WEAK], move_frame="toward")  # UAV at (0, 0); devices (10, 0), (300, 300)
    low, high = env.action_spec["action", "params"].space.low, env.action_spec["action", "params"].space.high
    assert torch.equal(low[:3], torch.tensor([-40.0, -40.0, 0.0])) and torch.equal(
        high[:3], torch.tensor([40.0, 40.0, 1.0])
    )
    assert torch.equal(act(env, env.reset(), device=0)["uav_position"], torch.tensor([10.0, 0.0]))
    assert torch.equal(act(env, env.reset(), device=1)["uav_position"], torch.tensor([20.0, 20.0]))
    # toward (20, 20) plus (-30, -5) is (-10, 15): a move to (-10, 15), clipped to the area at (0, 15)
    out = act(env, env.reset(), device=1, a_x=-30.0, a_y=-5.0)
    assert torch.equal(out["uav_position"], torch.tensor([0.0, 15.0])) and out["clipped"].item()
    # the sum is clipped to a_max per axis: toward (20, 20) plus (15, -45) flies (20, -20) from (0, 30)
    state = env.reset()
    state["uav_position"] = torch.tensor([0.0, 30.0])
    assert torch.equal(act(env, state, device=1, a_x=15.0, a_y=-45.0)["uav_position"], torch.tensor([20.0, 10.0]))


def test_paper_accounting_checks_pre_harvest_buffer_and_never_spends():
    gain = [STRONG * 200, WEAK]  # harvests 0.5 * 0.7 * 2e-5 = 7e-6 J in 0.5 s: fills the buffer
    corrected = act(*(lambda e: (e, e.reset()))(hand_env(gain, e_init=0.2)), device=0, delta=0.5)
    paper = act(*(lambda e: (e, e.reset()))(hand_env(gain, e_init=0.2, energy_accounting="paper")), device=0, delta=0.5)
    assert corrected["uploaded"].item() and not paper["uploaded"].item()
    assert corrected["energy"][0].item() == pytest.approx(1e-6 - 5e-7, rel=1e-5)
    assert paper["energy"][0].item() == pytest.approx(1e-6, rel=1e-6)
    rich = hand_env([STRONG, WEAK], energy_accounting="paper")
    out = act(rich, rich.reset(), device=0, delta=0.5)
    assert out["uploaded"].item() and out["energy"][0].item() == pytest.approx(1e-6)


def test_clipped_move_is_penalised_and_only_the_flown_move_costs():
    env = hand_env([WEAK, WEAK])
    state = env.reset()  # UAV at (0, 0)
    out = act(env, state, device=1, a_x=-5.0, a_y=3.0, delta=0.0)
    assert torch.equal(out["uav_position"], torch.tensor([0.0, 3.0]))
    assert out["clipped"].item()
    flown = float(propulsion_power(3.0, env.config))
    assert out["uav_energy"].item() == pytest.approx(flown, rel=1e-6)
    expected = -2.0 - flown / 10.0 - 10.0  # mean AoI after the slot, energy / omega, penalty r1
    assert out["reward"].item() == pytest.approx(expected, rel=1e-6)


def test_actions_outside_bounds_are_clamped():
    env = hand_env([WEAK, WEAK])
    out = act(env, env.reset(), device=1, a_x=50.0, a_y=0.0, delta=3.0)
    assert out["uav_position"][0].item() == 20.0
    assert out["uav_energy"].item() == pytest.approx(float(propulsion_power(20.0, env.config)) + 1.0, rel=1e-6)


def test_delta_aoi_reward_and_charging_energy():
    env = hand_env([STRONG, WEAK], aoi_reward="delta")
    state = env.reset()
    state["aoi"] = torch.tensor([4.0, 7.0])
    out = act(env, state, device=0, delta=0.25)
    charging = 1.0 * 0.25
    flown = float(propulsion_power(0.0, env.config))
    assert out["uav_energy"].item() == pytest.approx(flown + charging, rel=1e-6)
    assert out["reward"].item() == pytest.approx((4 - 1) + (7 - 8) - (flown + charging) / 10.0, rel=1e-6)


def test_no_harvesting_forces_zero_charging():
    """delta = 0.8 asked, 0 applied: no charging energy, no harvest, and the upload window is the
    whole slot, so the (corrected) upload spends t_d P_D = 1e-6 J, not (t_d - 0.8) P_D."""
    env = hand_env([STRONG, STRONG], harvesting=False, e_init=1.0)
    out = act(env, env.reset(), device=1, delta=0.8)
    assert out["uav_energy"].item() == pytest.approx(float(propulsion_power(0.0, env.config)), rel=1e-6)
    assert out["energy"][0].item() == pytest.approx(1e-6, rel=1e-6)  # nothing harvested
    assert out["uploaded"].item()
    assert out["energy"][1].item() == pytest.approx(0.0, abs=1e-12)  # the whole slot's transmission
    charging = hand_env([STRONG, STRONG], e_init=1.0)  # the same slot with harvesting: a 0.2 s window
    assert act(charging, charging.reset(), device=1, delta=0.8)["energy"][1].item() == pytest.approx(8e-7, rel=1e-5)


def test_whole_slot_charging_never_uploads():
    env = hand_env([STRONG, STRONG], z_min=0.0)
    out = act(env, env.reset(), device=0, delta=1.0)
    assert not out["uploaded"].item()


def test_partial_reset_only_resets_masked_envs():
    env = RISUAVEnv(small_config(), batch_size=(3,), seed=0)
    state = env.reset()
    for _ in range(3):
        state = env.step(env.rand_action(state))["next"]
    state["_reset"] = torch.tensor([[True], [False], [True]])
    fresh = env.reset(state)
    assert torch.equal(fresh["slot"], torch.tensor([0, 3, 0]))
    assert torch.equal(fresh["aoi"][1], state["aoi"][1])
    assert torch.equal(fresh["aoi"][0], torch.ones(2))


def test_resampled_layouts_differ_between_envs_and_episodes():
    env = RISUAVEnv(SystemConfig(resample_layout=True), batch_size=(2,), seed=0)
    env.reset()
    first = env.device_positions.clone()
    assert not torch.equal(first[0], first[1])
    env.reset()
    assert not torch.equal(first, env.device_positions)


def test_resampled_ris_positions_differ_between_envs_and_episodes_at_their_heights():
    config = SystemConfig(resample_ris=True, ris_positions=[[200.0, 200.0, 20.0], [50.0, 350.0, 12.0]])
    env = RISUAVEnv(config, batch_size=(64,), seed=0)
    state = env.reset()
    first = state["ris_positions"]
    assert first.shape == (64, 2, 3) and torch.equal(first, env.ris_positions)
    assert not torch.equal(first[0], first[1])
    assert torch.equal(first[..., 2], torch.tensor([20.0, 12.0]).expand(64, 2))  # the heights kept
    assert (first[..., :2] >= 0).all() and (first[..., :2] <= 400).all() and first[..., :2].std() > 80
    assert torch.equal(env.rand_step(state)["next", "ris_positions"], first)  # fixed within an episode
    assert not torch.equal(env.reset()["ris_positions"], first)


def test_resample_ris_share_keeps_the_configured_ris_in_the_other_episodes():
    """A share s of the episodes draws its RISs anew, the others keep ``ris_positions``: about s
    of 400 envs at every reset, each env drawing afresh; at the default share 1, none."""
    config = SystemConfig(resample_ris=True, ris_positions=[[200.0, 200.0, 20.0]])
    for share in (0.0, 0.3):
        env = RISUAVEnv(config.replace(resample_ris_share=share), batch_size=(400,), seed=0)
        kept = [(env.reset()["ris_positions"] == torch.tensor([200.0, 200.0, 20.0])).all(-1).all(-1) for _ in range(2)]
        if share == 0.0:
            assert kept[0].all() and kept[1].all()
        else:
            assert all(0.62 < k.float().mean().item() < 0.78 for k in kept) and not torch.equal(*kept)
    every = RISUAVEnv(config, batch_size=(400,), seed=0).reset()["ris_positions"]
    assert not (every == torch.tensor([200.0, 200.0, 20.0])).all(-1).any()


def test_one_ris_share_places_every_surface_on_the_first_in_that_share_of_episodes():
    """About the share of 400 envs have both RISs on the first one's point, drawn again at each
    reset; the others two apart."""
    config = SystemConfig(resample_ris=True, ris_positions=[[200.0, 200.0, 20.0]] * 2, one_ris_share=0.25)
    env = RISUAVEnv(config, batch_size=(400,), seed=0)
    single = [(lambda ris: (ris[:, 0] == ris[:, 1]).all(-1))(env.reset()["ris_positions"]) for _ in range(2)]
    assert all(0.18 < s.float().mean().item() < 0.32 for s in single) and not torch.equal(*single)


def test_the_ris_shares_are_inert_on_the_fixed_scenarios_a_trained_run_is_tested_on():
    """A run trained with both shares is evaluated with ``resample_ris=false`` (its test set,
    ``ris-eval``): the env builds and keeps the configured RISs at every reset."""
    surfaces = [[200.0, 200.0, 20.0], [50.0, 350.0, 12.0]]
    trained = SystemConfig(resample_ris=True, ris_positions=surfaces, resample_ris_share=0.5, one_ris_share=0.5)
    env = RISUAVEnv(trained.replace(resample_ris=False), batch_size=(4,), seed=0)
    for _ in range(2):
        assert torch.equal(env.reset()["ris_positions"], torch.tensor(surfaces).expand(4, 2, 3))


@pytest.mark.parametrize("phase", ["ao", "optimal"])
def test_coincident_surfaces_serve_as_the_one_they_stand_on(phase):
    """Two RISs at one point give every device the gains of that one RIS alone (the episodes of
    one RIS that `one_ris_share` draws)."""
    surface = [120.0, 260.0, 15.0]
    one, two = (RISUAVEnv(SystemConfig(ris_positions=[surface] * r, phase=phase), batch_size=(6,)) for r in (1, 2))
    position = torch.rand(6, 2, generator=torch.Generator().manual_seed(0)) * 400
    gains = []
    for env in (one, two):
        env.generator.manual_seed(7)
        gains.append(env._gains(position, torch.tensor([0, 3, 8, 1, 2, 5])))
    torch.testing.assert_close(gains[0], gains[1], rtol=1e-6, atol=0.0)


SURFACES = [[120.0, 260.0, 15.0], [250.0, 330.0, 25.0]]  # layout 0: devices 0, 3, 8 nearest the second


def resampled_and_fixed(phase: str):
    """An env drawing its RISs, with both RISs placed at ``SURFACES`` in every env, and the env
    whose config has them there; the same generator state."""
    fixed = RISUAVEnv(SystemConfig(ris_positions=SURFACES, phase=phase), batch_size=(6,), seed=1)
    resampled = RISUAVEnv(fixed.config.replace(resample_ris=True), batch_size=(6,), seed=1)
    state = resampled.reset()
    resampled.set_layout(resampled.device_positions, torch.tensor(SURFACES))
    state["ris_positions"] = resampled.ris_positions.clone()
    fixed.reset()
    resampled.generator.set_state(fixed.generator.get_state())
    return resampled, fixed, state


@pytest.mark.parametrize("phase", ["ao", "optimal"])
def test_gains_over_drawn_ris_positions_equal_those_of_the_env_configured_with_them(phase):
    """The batched path of resample_ris (per-env RIS links, serving RIS and UAV-RIS channel)
    against the shared path of a config with the same two RISs: every device's gain, with
    devices served by either RIS scheduled."""
    resampled, fixed, _ = resampled_and_fixed(phase)
    position = torch.rand(6, 2, generator=torch.Generator().manual_seed(0)) * 400
    scheduled = torch.tensor([0, 3, 8, 1, 2, 5])
    gains = {}
    for name, env in (("resampled", resampled), ("fixed", fixed)):
        env.generator.manual_seed(7)
        gains[name] = env._gains(position, scheduled)
    torch.testing.assert_close(gains["resampled"], gains["fixed"], rtol=1e-5, atol=0.0)


def test_greedy_and_the_device_tokens_see_the_drawn_ris_positions():
    """Greedy's decisions and the attention policy's device tokens on RISs drawn by resample_ris
    and placed at SURFACES equal those of the env configured with SURFACES."""
    from ris_torchrl.modules.attention import device_features
    from ris_torchrl.policies import GreedyPolicy

    resampled, fixed, state = resampled_and_fixed("ao")
    state["uav_position"] = torch.rand(6, 2, generator=torch.Generator().manual_seed(0)) * 400
    decided = {}
    for name, env in (("resampled", resampled), ("fixed", fixed)):
        given = state.clone()
        given["ris_positions"] = env.ris_positions.expand(6, 2, 3)
        decided[name] = GreedyPolicy(env)(given)
        decided[name]["tokens"] = device_features(env, given)
    for key in (("action", "discrete"), ("action", "params"), "tokens"):
        torch.testing.assert_close(decided["resampled"][key], decided["fixed"][key])


def test_fixed_layout_is_shared_by_the_batch():
    env = RISUAVEnv(batch_size=(4,), seed=0)
    assert torch.equal(env.device_positions[0], env.device_positions[3])


def test_random_start_inside_area():
    env = RISUAVEnv(SystemConfig(random_start=True), batch_size=(64,), seed=0)
    start = env.reset()["uav_position"]
    assert start.min() >= 0 and start.max() <= 400 and start.std() > 50


def test_two_ris_nearest_serves():
    """The RIS nearest the scheduled device serves the slot (Remark 1): with RIS a near device 0
    and b near device 1, the scheduled device's gain is that of the system with its near RIS
    alone (the same channel draws), not that of the system with the far one alone."""
    a, b = [50.0, 50.0, 20.0], [350.0, 350.0, 20.0]
    layout = dict(n_devices=2, device_positions=[[60.0, 40.0], [340.0, 330.0]], phase="optimal")

    def gain(ris, scheduled):
        env = RISUAVEnv(SystemConfig(ris_positions=ris, **layout), seed=0)
        return env._gains(torch.tensor([200.0, 200.0]), torch.tensor(scheduled))[scheduled].item()

    assert RISUAVEnv(SystemConfig(ris_positions=[a, b], **layout), seed=0)._serving.tolist() == [0, 1]
    for scheduled, near, far in ((0, a, b), (1, b, a)):
        both = gain([a, b], scheduled)
        assert both == pytest.approx(gain([near], scheduled), rel=1e-6)
        assert both != pytest.approx(gain([far], scheduled), rel=1e-2)
    rollout = RISUAVEnv(SystemConfig(ris_positions=[a, b], phase="optimal"), batch_size=(16,), seed=0).rollout(10)
    assert torch.isfinite(rollout["next", "reward"]).all()


def test_observation_is_normalised_state_and_device_offsets():
    env = RISUAVEnv(batch_size=(2,), seed=0)
    out = env.rollout(7)["next"][:, -1]
    cfg = env.config
    offsets = (env.device_positions - out["uav_position"][:, None, :]).flatten(-2) / 400.0
    expected = torch.cat(
        [out["uav_position"] / 400.0, out["aoi"] / cfg.n_slots, out["energy"] / cfg.e_max, offsets], -1
    )
    assert torch.allclose(out["observation"], expected)
    paper = RISUAVEnv(SystemConfig(observe_offsets=False), batch_size=(2,), seed=0)
    last = paper.rollout(7)["next"][:, -1]
    eq23 = torch.cat([last["uav_position"] / 400.0, last["aoi"] / cfg.n_slots, last["energy"] / cfg.e_max], -1)
    assert torch.allclose(last["observation"], eq23)


def test_reduced_draw_of_unscheduled_devices_has_the_full_channel_distribution():
    """Only the scheduled device's scattered vector is drawn in full; the others' reflected sum is
    drawn as one complex normal. With fixed phases, compare against full Monte Carlo."""
    from ris_torchrl.envs import channels

    cfg = SystemConfig(n_devices=2, device_positions=[[180.0, 230.0], [240.0, 170.0]], phase="fixed")
    batch = 40_000
    env = RISUAVEnv(cfg, batch_size=(batch,), seed=0)
    position = torch.tensor([205.0, 195.0]).expand(batch, 2)
    gain = env._gains(position, torch.zeros(batch, dtype=torch.long))[:, 1]  # device 1 not scheduled

    gen = torch.Generator().manual_seed(1)
    uav = torch.tensor([205.0, 195.0, cfg.h_u])
    ris = torch.tensor(cfg.ris_positions[0])
    device = torch.tensor([[240.0, 170.0, 0.0]])
    h_direct = channels.direct_channel(
        channels.distance(uav, device[0]).expand(batch), channels.complex_normal((batch,), gen, "cpu"), cfg
    )
    h_rd = channels.ris_device_channel(
        ris, device.expand(batch, 1, 3), channels.complex_normal((batch, 1, 64), gen, "cpu"), cfg
    )[:, 0]
    phi = channels.phase_shifts(torch.full((64,), 1), cfg.bits)
    full = (h_direct + (h_rd * channels.uav_ris_channel(uav, ris, cfg) * phi).sum(-1)).abs().square()
    assert gain.mean().item() == pytest.approx(full.mean().item(), rel=0.03)
    assert gain.square().mean().item() == pytest.approx(full.square().mean().item(), rel=0.08)

"""Greedy's candidate actions and the rollout planner that chooses among them."""

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.policies import GreedyCandidates, GreedyPolicy, RolloutPolicy


def states(slots: int = 15, frame: str = "toward"):
    """States along a Greedy rollout (8 envs) and the env."""
    env = RISUAVEnv(SystemConfig(n_slots=slots, move_frame=frame), batch_size=(8,), seed=2)
    return env.rollout(slots, GreedyPolicy(env)).reshape(-1), env


def blocks_of(discrete, params, n):
    """The scheduled device's block (..., 3) of each action."""
    blocks = params.unflatten(-1, (n, 3))
    return blocks.gather(-2, discrete[..., None, None].expand(*discrete.shape, 1, 3))[..., 0, :]


@pytest.mark.parametrize("frame", ["toward", "absolute"])
def test_candidates_are_greedy_then_each_device_then_greedy_charging(frame):
    rollout, env = states(frame=frame)
    big = RISUAVEnv(env.config, batch_size=rollout.batch_size, seed=0)  # the same fixed layout
    n, cfg = env.config.n_devices, env.config
    discrete, params = GreedyCandidates(big)(rollout)
    assert discrete.shape == (rollout.shape[0], n + 2) and params.shape == (rollout.shape[0], n + 2, 3 * n)
    greedy = GreedyPolicy(big)(rollout.select("uav_position", "aoi", "energy").clone())
    assert torch.equal(discrete[:, 0], greedy["action", "discrete"])
    assert torch.equal(params[:, 0], greedy["action", "params"])
    assert torch.equal(discrete[:, 1:-1], torch.arange(n).expand(rollout.shape[0], n))
    # candidate 1 + n flies where Greedy flies for target n and charges the rest of the slot
    position = rollout["uav_position"]
    waypoints = GreedyPolicy(big).waypoints(position, rollout["energy"])
    expected_move = (waypoints - position[:, None]).clamp(-cfg.a_max, cfg.a_max)
    device = torch.arange(n).expand(rollout.shape[0], n)
    block = blocks_of(device, params[:, 1:-1], n)
    move = big.move_of(device, position[:, None].expand(-1, n, -1), block[..., :2])
    assert torch.allclose(move, expected_move, atol=1e-4)
    assert ((block[..., 2] >= 0) & (block[..., 2] <= cfg.t_d)).all() and (block[..., 2] < cfg.t_d).any()
    # the last candidate: Greedy's device and move, a whole-slot charge
    last, first = blocks_of(discrete[:, -1], params[:, -1], n), blocks_of(discrete[:, 0], params[:, 0], n)
    assert torch.equal(discrete[:, -1], discrete[:, 0]) and torch.equal(last[:, :2], first[:, :2])
    assert torch.equal(last[:, 2], torch.full_like(last[:, 2], cfg.t_d))


def test_rollout_compares_candidates_on_common_random_numbers():
    """Identical candidates get identical simulated scores (each replays the same draws); the
    next decision draws afresh."""
    rollout, env = states()
    state = rollout[:4]
    planner = RolloutPolicy(RISUAVEnv(env.config, batch_size=(4,), seed=0), horizon=5, samples=3, seed=1)
    discrete, params = planner.candidates(state)
    same = planner.scores(state, discrete[:, :1].expand(-1, 3), params[:, :1].expand(-1, 3, -1))
    assert torch.equal(same[:, 0], same[:, 1]) and torch.equal(same[:, 1], same[:, 2])
    again = planner.scores(state, discrete[:, :1], params[:, :1])
    assert not torch.equal(again[:, 0], same[:, 0])


def test_rollout_takes_the_candidate_of_the_best_score(monkeypatch):
    rollout, env = states()
    state = rollout[:4].clone()
    planner = RolloutPolicy(RISUAVEnv(env.config, batch_size=(4,), seed=0), horizon=2, samples=1, seed=1)
    discrete, params = planner.candidates(state)
    best = torch.tensor([3, 0, 11, 7])
    scores = torch.zeros(4, 12).scatter(-1, best[:, None], 1.0) - 5.0
    monkeypatch.setattr(planner, "scores", lambda *args: scores)
    chosen = planner(state)
    assert torch.equal(chosen["action", "discrete"], discrete[torch.arange(4), best])
    assert torch.equal(chosen["action", "params"], params[torch.arange(4), best])


def test_rollout_scores_no_slot_past_the_episode_end():
    """At the last slot a horizon of 5 scores one slot: the candidate's own reward."""
    rollout, env = states(slots=6)
    last = rollout.reshape(8, 6)[:, -1].clone()  # slot 5 of 6
    planner = RolloutPolicy(RISUAVEnv(env.config, batch_size=(8,), seed=0), horizon=5, samples=1, seed=1)
    discrete, params = planner.candidates(last)
    scores = planner.scores(last, discrete[:, :1], params[:, :1])
    planner.generator.manual_seed(1)
    sim, _ = planner.simulator(torch.Size((8, 1)))
    step = last.select("uav_position", "aoi", "energy", "slot").unsqueeze(-1).clone()
    step["action", "discrete"], step["action", "params"] = discrete[:, :1], params[:, :1]
    planner.generator.manual_seed(1)
    assert torch.allclose(scores[:, 0], sim._step(step)["reward"][:, 0, 0])


def test_rollout_refuses_bad_options():
    env = RISUAVEnv(SystemConfig(), batch_size=(1,), seed=0)
    with pytest.raises(ValueError, match=r"horizon=0 is invalid: allowed an integer in \[1, 1000000\]"):
        RolloutPolicy(env, horizon=0)
    with pytest.raises(ValueError, match="score='energy' is invalid: allowed one of reward, aoi"):
        RolloutPolicy(env, score="energy")


@pytest.mark.parametrize("switch", ["resample_layout", "resample_ris"])
def test_the_planners_simulator_follows_the_layout_drawn_at_each_reset(switch):
    """With a layout drawn at every reset (devices or RISs), the planner simulates the env's
    current one, not the one it first saw."""
    env = RISUAVEnv(SystemConfig(n_slots=6, **{switch: True}), batch_size=(2,), seed=0)
    planner = RolloutPolicy(env, horizon=2, samples=3, seed=1)
    for _ in range(2):
        planner(env.reset())
        sim = planner.simulator(torch.Size((2, 3)))[0]
        assert torch.equal(sim.device_positions, env.device_positions[:, None].expand(2, 3, -1, -1))
        ris = env.ris_positions[:, None].expand(2, 3, -1, -1) if switch == "resample_ris" else env.ris_positions
        assert torch.equal(sim.ris_positions, ris)

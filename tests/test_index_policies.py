"""The AoI index policies: their indices against an independent computation of one device's
average cost, the service slots against stepping the move rule, and the target they choose."""

import numpy as np
import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.policies import GreedyPolicy, MaxWeightPolicy, WhittlePolicy


def threshold_cost(threshold: int, p: float, charge: float, ages: int = 400) -> float:
    """The long-run average of age + charge per transmission of one device that transmits from
    age ``threshold`` on, each transmission heard with probability ``p``: the stationary
    distribution of the (truncated) age chain, solved as a linear system."""
    transition = np.zeros((ages, ages))
    for h in range(1, ages + 1):
        up = min(h, ages - 1)  # the last age absorbs the (negligible) tail
        if h >= threshold:
            transition[h - 1, 0] += p
            transition[h - 1, up] += 1 - p
        else:
            transition[h - 1, up] += 1.0
    system = transition.T - np.eye(ages)
    system[-1] = 1.0  # one balance equation is redundant: the probabilities sum to one instead
    stationary = np.linalg.solve(system, np.r_[np.zeros(ages - 1), 1.0])
    cost = np.arange(1, ages + 1) + charge * (np.arange(1, ages + 1) >= threshold)
    return float(stationary @ cost)


@pytest.mark.parametrize("p", [1.0, 0.5, 0.2])
@pytest.mark.parametrize("age", [1, 3, 8])
def test_the_whittle_index_is_the_charge_at_which_sending_now_and_one_slot_later_cost_the_same(p, age):
    charge = WhittlePolicy.index(torch.tensor(float(age)), torch.tensor(p)).item()
    now, later = threshold_cost(age, p, charge), threshold_cost(age + 1, p, charge)
    assert now == pytest.approx(later, rel=1e-6)
    assert threshold_cost(age, p, charge * 1.2) > threshold_cost(age + 1, p, charge * 1.2)  # dearer: wait


@pytest.mark.parametrize("p", [1.0, 0.3])
def test_the_max_weight_index_is_the_expected_drop_of_the_squared_age(p):
    """Sending at age h: E[h'^2] = p 1 + (1 - p) (h + 1)^2 against (h + 1)^2 when not sent."""
    ages = torch.arange(1.0, 20.0)
    drop = (ages + 1) ** 2 - (p * 1.0 + (1 - p) * (ages + 1) ** 2)
    assert torch.allclose(MaxWeightPolicy.index(ages, torch.tensor(p)), drop)


def two_devices(far_age: float, near_age: float, **system):
    """A UAV at the corner, a device near it and one across the area, buffers full (``system``:
    other settings of the `SystemConfig`)."""
    config = SystemConfig(
        n_devices=2, device_positions=[[30.0, 0.0], [380.0, 380.0]], ris_positions=[[200.0, 200.0, 20.0]], **system
    )
    env = RISUAVEnv(config, batch_size=(1,), seed=0)
    state = env.reset()
    state["aoi"] = torch.tensor([[near_age, far_age]])
    return env, state


@pytest.mark.parametrize("start", [[0.0, 0.0], [250.0, 60.0]])
def test_the_service_slots_are_those_of_stepping_the_move_rule(start):
    """s_n is the first k >= 1 at which device n can upload after k moves toward its waypoint,
    from the corner and from a start with a device on either side (moves of both signs)."""
    env, state = two_devices(far_age=10.0, near_age=9.0, uav_start=start)
    policy = MaxWeightPolicy(env)
    position, energy = state["uav_position"], state["energy"]
    waypoints = policy.waypoints(position, energy)
    slots = policy.service_slots(position, waypoints)[0]
    for n in range(2):
        here, k = position[0].clone(), 0
        while True:
            k += 1
            here = here + (waypoints[0, n] - here).clamp(-20.0, 20.0)
            tau = policy._upload_time(here[None, None])[0, 0, n]
            if tau <= env.config.t_d:
                break
        assert slots[n].item() == k, n
    assert slots[1].item() > 5 and (slots[0].item() == 1 or start != [0.0, 0.0])


def test_a_device_no_point_serves_takes_one_slot_more_than_crossing_the_area():
    """With packets no channel carries within a slot, s_n = ceil(max(x_max, y_max) / a_max) + 1."""
    env, state = two_devices(far_age=10.0, near_age=9.0, z_min=1e12)
    policy = MaxWeightPolicy(env)
    position = state["uav_position"]
    slots = policy.service_slots(position, policy.waypoints(position, state["energy"]))
    assert slots.tolist() == [[400.0 / 20.0 + 1, 400.0 / 20.0 + 1]]


def test_the_indices_score_the_devices_with_one_upload_per_service_slots():
    """The priorities of the two-device state, by hand from p_n = 1 / s_n: Max-Weight p h (h + 2),
    Whittle h (p h + 2 - p) / 2."""
    env, state = two_devices(far_age=10.0, near_age=9.0)
    position, aoi = state["uav_position"], state["aoi"]
    for policy, by_hand in (
        (MaxWeightPolicy, lambda h, p: p * h * (h + 2)),
        (WhittlePolicy, lambda h, p: h * (p * h + 2 - p) / 2),
    ):
        chooser = policy(env)
        waypoints = chooser.waypoints(position, state["energy"])
        slots = chooser.service_slots(position, waypoints)[0].tolist()
        expected = [by_hand(h, 1.0 / s) for h, s in zip(aoi[0].tolist(), slots)]
        assert chooser.target_priority(position, aoi, waypoints)[0].tolist() == pytest.approx(expected), policy.__name__


def target_move(policy, env, state) -> torch.Tensor:
    """The move (2,) the policy flies from ``state``: toward the target it chose."""
    position, energy = state["uav_position"], state["energy"]
    _, move, _ = policy.decide(position, state["aoi"], energy, policy.waypoints(position, energy))
    return move[0]


def test_an_index_policy_flies_to_a_near_device_before_a_slightly_older_far_one():
    """Greedy flies toward the oldest (the far one, age 10, up and right); both indices toward
    the near device of age 9 that the UAV can serve now (p = 1 against p = 1 / s_far, along x)."""
    for policy, move in ((GreedyPolicy, [20.0, 20.0]), (MaxWeightPolicy, [20.0, 0.0]), (WhittlePolicy, [20.0, 0.0])):
        env, state = two_devices(far_age=10.0, near_age=9.0)
        assert target_move(policy(env), env, state).tolist() == move, policy.__name__
    env, state = two_devices(far_age=60.0, near_age=9.0)  # old enough: the far device wins
    for policy in (MaxWeightPolicy, WhittlePolicy):
        assert target_move(policy(env), env, state).tolist() == [20.0, 20.0], policy.__name__


def test_with_equal_service_slots_the_indices_choose_greedys_target():
    """Ranked by age alone when every device is as quick to serve (here all within reach now)."""
    config = SystemConfig(
        x_max=40.0, y_max=40.0, n_devices=4, ris_positions=[[20.0, 20.0, 20.0]], uav_start=[20.0, 20.0]
    )
    env = RISUAVEnv(config, batch_size=(6,), seed=2)
    state = env.reset()
    state["aoi"] = torch.rand(6, 4, generator=torch.Generator().manual_seed(0)) * 30 + 1
    greedy = GreedyPolicy(env)(state.clone())["action", "discrete"]
    for policy in (MaxWeightPolicy, WhittlePolicy):
        assert torch.equal(policy(env)(state.clone())["action", "discrete"], greedy)

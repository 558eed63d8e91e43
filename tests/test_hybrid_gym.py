"""HybridGymEnv on a small gymnasium env with each tuple action layout."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from torchrl.envs.utils import check_env_specs

from hybrid_tasks import ToyHybridGym
from ris_torchrl.envs.hybrid_gym import HybridGymEnv
from ris_torchrl.modules import HybridActionLayout, make_pdqn_modules

LOW = np.array([0.0, -2.0, -2.0, -1.0])
HIGH = np.array([1.0, 2.0, 2.0, 1.0])


def make_env(layout):
    if layout == "tuple":
        return HybridGymEnv(ToyHybridGym("tuple"))
    return HybridGymEnv(ToyHybridGym("box"), param_sizes=(1, 2, 1))


@pytest.mark.parametrize("layout", ["tuple", "box"])
def test_specs_and_check_env_specs(layout):
    env = make_env(layout)
    check_env_specs(env)
    assert env.param_sizes == (1, 2, 1)
    assert env.action_keys == [("action", "discrete"), ("action", "params")]
    params = env.action_spec["action", "params"]
    np.testing.assert_allclose(params.space.low.numpy(), LOW)
    np.testing.assert_allclose(params.space.high.numpy(), HIGH)
    assert env.action_spec["action", "discrete"].n == 3
    # Box(2) raveled, then Discrete(3) one-hot
    assert env.observation_spec["observation"].shape == (5,)
    layout_from_env = HybridActionLayout.from_spec(env.action_spec, env.param_sizes)
    assert layout_from_env.num_params == 4


@pytest.mark.parametrize("layout", ["tuple", "box"])
def test_actions_reach_gymnasium_in_its_layout(layout):
    env = make_env(layout)
    env.set_seed(0)
    td = env.reset()
    assert td["observation"].dtype == torch.float32
    assert td["observation"][2:].sum() == 1  # one-hot of the Discrete part
    td["action", "discrete"] = torch.tensor(1)
    td["action", "params"] = torch.tensor([0.5, 1.5, -1.0, 0.25])
    td = env.step(td)
    discrete, parameters = env._env.last_action
    assert discrete == 1
    if layout == "tuple":
        assert [block.tolist() for block in parameters] == [[0.5], [1.5, -1.0], [0.25]]
    else:
        assert parameters.tolist() == [0.5, 1.5, -1.0, 0.25]
    assert td["next", "reward"].item() == pytest.approx(0.5)


def test_rollout_with_the_pdqn_policy_terminates():
    env = make_env("tuple")
    modules = make_pdqn_modules(
        env.observation_spec,
        env.action_spec,
        param_sizes=env.param_sizes,
        multipass=True,
        actor_hidden_sizes=(8,),
        critic_hidden_sizes=(8,),
    )
    rollout = env.rollout(20, modules.policy)
    assert rollout.shape == (5,) and rollout["next", "terminated"][-1].item()
    assert not rollout["next", "truncated"].any()


def test_seeding_is_reproducible():
    first, second = make_env("tuple"), make_env("tuple")
    first.set_seed(3)
    second.set_seed(3)
    torch.testing.assert_close(first.reset()["observation"], second.reset()["observation"])


class _Spaces(gym.Env):
    def __init__(self, action_space, observation_space=None):
        self.action_space = action_space
        self.observation_space = spaces.Box(-1, 1, (2,)) if observation_space is None else observation_space


@pytest.mark.parametrize(
    "action_space, observation_space, match",
    [
        (spaces.Box(-1, 1, (2,)), spaces.Box(-1, 1, (2,)), "supported: Tuple"),
        (
            spaces.Tuple((spaces.Discrete(2), spaces.Tuple((spaces.Box(-1, 1, (1,)),)))),
            spaces.Box(-1, 1, (2,)),
            "one Box per discrete action",
        ),
        (
            spaces.Tuple((spaces.Discrete(2), spaces.Box(-np.inf, np.inf, (2,)))),
            spaces.Box(-1, 1, (2,)),
            "finite bounds",
        ),
        (
            spaces.Tuple((spaces.Discrete(2), spaces.Box(-1, 1, (3,)))),
            spaces.Box(-1, 1, (2,)),
            "param_sizes must be given",
        ),
        (
            spaces.Tuple((spaces.Discrete(2), spaces.Box(-1, 1, (2,)))),
            spaces.Dict({"a": spaces.Box(-1, 1, (2,))}),
            "supported: Box, Discrete",
        ),
    ],
)
def test_unsupported_spaces_raise(action_space, observation_space, match):
    with pytest.raises(ValueError, match=match):
        HybridGymEnv(_Spaces(action_space, observation_space))


def test_param_sizes_must_match_the_box():
    action_space = spaces.Tuple((spaces.Discrete(2), spaces.Box(-1, 1, (3,))))
    with pytest.raises(ValueError, match="param_sizes must hold K=2"):
        HybridGymEnv(_Spaces(action_space), param_sizes=(1, 1))


def test_make_by_id():
    gym.register("ToyHybrid-v0", entry_point=ToyHybridGym)
    try:
        env = HybridGymEnv("ToyHybrid-v0", layout="tuple")
        assert env.param_sizes == (1, 2, 1)
    finally:
        gym.registry.pop("ToyHybrid-v0")

"""Modules: shapes and bounds from specs, multi-pass independence, policy, exploration, vmap."""

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.data import Bounded, Categorical, Composite
from torchrl.envs.utils import ExplorationType, set_exploration_type

from hybrid_tasks import make_specs
from ris_torchrl.modules import (
    BoundedMLP,
    HybridActionLayout,
    HybridEGreedyModule,
    ParamQNet,
    from_unit,
    make_pddpg_modules,
    make_pdqn_modules,
    to_unit,
)

LAYOUTS = [(3,), (1, 2, 1), (3, 3, 3, 3), (2, 0, 1)]
SMALL = dict(actor_hidden_sizes=(16,), critic_hidden_sizes=(16,))


def observations(*batch):
    return TensorDict(observation=torch.randn(*batch, 5) * 50, batch_size=batch)


@pytest.mark.parametrize("param_sizes", LAYOUTS)
@pytest.mark.parametrize("multipass", [False, True])
def test_pdqn_shapes_and_bounds(param_sizes, multipass):
    observation_spec, action_spec = make_specs(param_sizes)
    modules = make_pdqn_modules(observation_spec, action_spec, multipass=multipass, param_sizes=param_sizes, **SMALL)
    layout = modules.layout
    assert layout.param_sizes == param_sizes and layout.num_actions == len(param_sizes)
    td = modules.policy(observations(2, 7))
    params, values = td["action", "params"], td["action_value"]
    assert params.shape == (2, 7, sum(param_sizes)) and values.shape == (2, 7, len(param_sizes))
    assert (params >= layout.low).all() and (params <= layout.high).all()
    assert torch.equal(td["action", "discrete"], values.argmax(-1))
    assert action_spec["action"].is_in(td["action"][0, 0].to_dict())


def test_default_param_sizes_are_equal_blocks():
    observation_spec, action_spec = make_specs((2, 2, 2))
    assert make_pdqn_modules(observation_spec, action_spec, **SMALL).layout.param_sizes == (2, 2, 2)


@pytest.mark.parametrize(
    "param_sizes, match",
    [((1, 2), "one entry per discrete action"), ((1, 2, 2), "sum to P=4"), ((-1, 4, 1), "non-negative")],
)
def test_bad_param_sizes_raise(param_sizes, match):
    observation_spec, action_spec = make_specs((1, 2, 1))
    with pytest.raises(ValueError, match=match):
        make_pdqn_modules(observation_spec, action_spec, param_sizes=param_sizes)


def test_uneven_default_and_bad_specs_raise():
    observation_spec, action_spec = make_specs((1, 2, 1))
    with pytest.raises(ValueError, match="param_sizes must be given"):
        make_pdqn_modules(observation_spec, action_spec)
    with pytest.raises(ValueError, match="action_spec"):
        make_pdqn_modules(observation_spec, Composite(action=Categorical(3)))
    with pytest.raises(ValueError, match="observation_spec"):
        make_pdqn_modules(observation_spec, action_spec, param_sizes=(1, 2, 1), observation_key="obs")
    infinite = Composite(discrete=Categorical(1), params=Bounded(0.0, float("inf"), (2,)))
    with pytest.raises(ValueError, match="finite bounds"):
        make_pdqn_modules(observation_spec, infinite)


def test_multipass_q_k_ignores_other_blocks():
    param_sizes = (1, 2, 1)
    observation_spec, action_spec = make_specs(param_sizes)
    critic = make_pdqn_modules(
        observation_spec, action_spec, multipass=True, param_sizes=param_sizes, **SMALL
    ).critic.module
    obs, params = torch.randn(6, 5), action_spec["action", "params"].rand((6,))
    values = critic(obs, params)
    changed = params.clone()
    changed[:, 1:3] = action_spec["action", "params"].rand((6,))[:, 1:3]  # block 1 only
    new_values = critic(obs, changed)
    torch.testing.assert_close(new_values[:, [0, 2]], values[:, [0, 2]])
    assert not torch.allclose(new_values[:, 1], values[:, 1])


def test_multipass_refuses_to_guess_the_blocks():
    """Boxes of sizes (2, 1, 3) would split evenly into (2, 2, 2): the multi-pass critic needs
    the sizes, so without them the factory says what to pass."""
    observation_spec, action_spec = make_specs((2, 1, 3))
    with pytest.raises(ValueError, match="param_sizes is required with multipass=True"):
        make_pdqn_modules(observation_spec, action_spec, multipass=True, **SMALL)
    modules = make_pdqn_modules(observation_spec, action_spec, multipass=True, param_sizes=(2, 1, 3), **SMALL)
    assert modules.layout.param_sizes == (2, 1, 3)


def test_joint_critic_q_k_sees_all_blocks():
    observation_spec, action_spec = make_specs((1, 2, 1))
    critic = make_pdqn_modules(observation_spec, action_spec, param_sizes=(1, 2, 1), **SMALL).critic.module
    obs, params = torch.randn(6, 5), action_spec["action", "params"].rand((6,))
    changed = params.clone()
    changed[:, 1:3] += 1.0
    assert not torch.allclose(critic(obs, changed)[:, 0], critic(obs, params)[:, 0])


def test_critic_input_is_normalised_by_the_bounds():
    low, high = torch.tensor([0.0, -1.0]), torch.tensor([1.0, 1.0])
    small = ParamQNet(3, HybridActionLayout((1, 1), low, high), hidden_sizes=(8,))
    large = ParamQNet(3, HybridActionLayout((1, 1), 1000 * low, 1000 * high), hidden_sizes=(8,))
    large.load_state_dict(small.state_dict() | {"low": large.low, "high": large.high})
    obs, unit = torch.randn(4, 3), torch.rand(4, 2) * 2 - 1
    torch.testing.assert_close(
        small(obs, from_unit(unit, low, high)), large(obs, from_unit(unit, 1000 * low, 1000 * high))
    )
    torch.testing.assert_close(to_unit(from_unit(unit, low, high), low, high), unit)


def test_actor_starts_mid_range():
    observation_spec, action_spec = make_specs((2, 2))
    modules = make_pdqn_modules(observation_spec, action_spec)  # paper defaults
    params = modules.actor(TensorDict(observation=torch.randn(8, 5), batch_size=[8]))["action", "params"]
    middle = (modules.layout.low + modules.layout.high) / 2
    assert ((params - middle).abs() < 1e-2 * (modules.layout.high - modules.layout.low)).all()


@pytest.mark.parametrize("param_sizes", [(3,), (1, 2, 1)])
def test_pddpg_shapes_and_bounds(param_sizes):
    observation_spec, action_spec = make_specs(param_sizes)
    modules = make_pddpg_modules(observation_spec, action_spec, param_sizes=param_sizes, **SMALL)
    td = modules.policy(observations(9))
    scores, params = td["action_scores"], td["action", "params"]
    assert scores.shape == (9, len(param_sizes)) and params.shape == (9, sum(param_sizes))
    assert (scores.abs() <= 1).all()
    assert (params >= modules.layout.low).all() and (params <= modules.layout.high).all()
    assert torch.equal(td["action", "discrete"], scores.argmax(-1))
    assert modules.critic(td)["state_action_value"].shape == (9, 1)


def test_actor_population_vmap_matches_individual_calls():
    observation_spec, action_spec = make_specs((1, 2, 1))
    actors = [
        make_pdqn_modules(observation_spec, action_spec, param_sizes=(1, 2, 1), **SMALL).actor.module for _ in range(3)
    ]
    population = TensorDict.from_modules(*actors, as_module=True)
    base = actors[0]

    def act(params, observation):
        with params.to_module(base):
            return base(observation)

    obs = torch.randn(4, 5)
    stacked = torch.vmap(act, (0, None))(population, obs)
    torch.testing.assert_close(stacked, torch.stack([actor(obs) for actor in actors]))


class TestHybridEGreedy:
    spec = make_specs((1, 2, 1))[1]

    def greedy(self, n=4000):
        td = TensorDict(action={"discrete": torch.zeros(n, dtype=torch.long)}, batch_size=[n])
        td["action", "params"] = torch.zeros(n, 4)  # inside [low, high] of every entry
        return td

    def test_epsilon_one_draws_uniform_actions(self):
        td = HybridEGreedyModule(self.spec, eps_init=1.0, eps_end=1.0)(self.greedy())
        counts = torch.bincount(td["action", "discrete"], minlength=3) / 4000
        torch.testing.assert_close(counts, torch.full((3,), 1 / 3), atol=0.03, rtol=0)
        space = self.spec["action", "params"].space
        unit = to_unit(td["action", "params"], space.low, space.high)
        assert unit.min() >= -1 and unit.max() <= 1 and (unit.mean(0).abs() < 0.05).all()

    def test_epsilon_zero_keeps_actions_and_noise_stays_in_bounds(self):
        kept = HybridEGreedyModule(self.spec, eps_init=0.0, eps_end=0.0)(self.greedy())
        assert (kept["action", "discrete"] == 0).all() and (kept["action", "params"] == 0).all()
        noisy = HybridEGreedyModule(self.spec, 0.0, 0.0, param_noise_std=5.0)(self.greedy())
        assert (noisy["action", "discrete"] == 0).all()
        low, high = self.spec["action", "params"].space.low, self.spec["action", "params"].space.high
        params = noisy["action", "params"]
        assert (params != 0).any() and (params >= low).all() and (params <= high).all()

    def test_random_device_only_keeps_the_actors_parameters(self):
        greedy = self.greedy()
        greedy["action", "params"] = torch.tensor([0.3, -0.2, 0.1, 0.4]).expand(4000, 4).clone()
        td = HybridEGreedyModule(self.spec, 1.0, 1.0, random_params=False)(greedy.clone())
        counts = torch.bincount(td["action", "discrete"], minlength=3) / 4000
        torch.testing.assert_close(counts, torch.full((3,), 1 / 3), atol=0.03, rtol=0)
        assert torch.equal(td["action", "params"], greedy["action", "params"])

    def test_annealing_and_deterministic_mode(self):
        module = HybridEGreedyModule(self.spec, eps_init=1.0, eps_end=0.2, annealing_num_steps=10)
        module.step(5)
        assert module.eps.item() == pytest.approx(0.6)
        module.step(100)
        assert module.eps.item() == pytest.approx(0.2)
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            td = HybridEGreedyModule(self.spec, 1.0, 1.0)(self.greedy())
        assert (td["action", "discrete"] == 0).all()

    def test_scores_mode_keeps_discrete_equal_to_argmax(self):
        td = self.greedy()
        td["action_scores"] = torch.tensor([1.0, -1.0, -1.0]).expand(4000, 3)
        module = HybridEGreedyModule(self.spec, 0.5, 0.5, scores_key="action_scores")
        td = module(td)
        assert torch.equal(td["action", "discrete"], td["action_scores"].argmax(-1))
        assert 0.2 < (td["action", "discrete"] != 0).float().mean() < 0.45

    def test_composes_with_policy(self):
        observation_spec, action_spec = make_specs((1, 2, 1))
        modules = make_pdqn_modules(observation_spec, action_spec, param_sizes=(1, 2, 1), **SMALL)
        policy = TensorDictSequential(modules.policy, HybridEGreedyModule(action_spec, 0.5))
        td = policy(observations(16))
        assert action_spec["action"].is_in(td["action"][0].to_dict())

    def test_bad_arguments_raise(self):
        with pytest.raises(ValueError, match="eps_end <= eps_init"):
            HybridEGreedyModule(self.spec, eps_init=0.1, eps_end=0.5)
        with pytest.raises(ValueError, match="annealing_num_steps"):
            HybridEGreedyModule(self.spec, annealing_num_steps=0)


def test_bounded_mlp_starts_at_the_requested_output():
    low, high = torch.tensor([-40.0, -40.0, 0.0]), torch.tensor([40.0, 40.0, 1.0])
    net = BoundedMLP(5, low, high, (16,), init_std=1e-6, init_output=torch.tensor([0.0, 10.0, 0.9]))
    out = net(torch.randn(7, 5))
    torch.testing.assert_close(out, torch.tensor([0.0, 10.0, 0.9]).expand(7, 3), atol=1e-3, rtol=0)
    mid = BoundedMLP(5, low, high, (16,), init_std=1e-6)(torch.randn(7, 5))
    torch.testing.assert_close(mid, torch.tensor([0.0, 0.0, 0.5]).expand(7, 3), atol=1e-3, rtol=0)

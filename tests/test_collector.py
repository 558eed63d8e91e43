"""EvolutionaryCollector: one batched rollout of the GA population and the RL actor per generation."""

import copy
import io

import pytest
import torch
from tensordict import TensorDict

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.collectors import EvolutionaryCollector, Population, actor_parameters
from ris_torchrl.modules import make_pdqn_modules

PSI, T = 4, 10
SIZES = dict(actor_hidden_sizes=(16,), critic_hidden_sizes=(16,))


def make_env(seed=0, batch=PSI + 1):
    return RISUAVEnv(SystemConfig(n_slots=T, n_devices=3), batch_size=(batch,), seed=seed)


def make_parts(seed=0, psi=PSI):
    """An env of batch psi + 1, the RL agent's modules and psi individual actor networks."""
    torch.manual_seed(seed)
    env = make_env(seed, psi + 1)
    modules = make_pdqn_modules(env.observation_spec, env.action_spec, **SIZES)
    nets = [
        make_pdqn_modules(env.observation_spec, env.action_spec, actor_init_std=0.3, **SIZES).actor.module
        for _ in range(psi)
    ]
    return env, modules, nets


def make_collector(seed=0, **kwargs):
    env, modules, nets = make_parts(seed)
    population = Population(nets, seed=seed)
    return EvolutionaryCollector(env, modules.actor, modules.critic, population, **kwargs), modules, nets


def collect(collector):
    """All the batches (iterating: ``list(collector)`` calls ``len``, see test_len)."""
    return [batch for batch in collector]


def assert_td_equal(x, y):
    assert set(x.keys(True, True)) == set(y.keys(True, True))
    for key in x.keys(True, True):
        assert torch.equal(x[key], y[key]), key


def greedy_step(td, actions, critic):
    """The hybrid greedy choice of Eq. 30 given the parameter actions of every row."""
    td["action", "params"] = actions
    critic(td)
    td["action", "discrete"] = td["action_value"].argmax(-1)
    return td


def test_actor_parameters_are_detached_copies_without_buffers():
    _, modules, _ = make_parts()
    net = modules.actor.module
    params = actor_parameters(net)
    names = {".".join(key) for key in params.keys(True, True)}
    assert names == {name for name, _ in net.named_parameters()}
    assert not any(name in names for name, _ in net.named_buffers())  # low / high bounds excluded
    for name, p in net.named_parameters():
        value = params[tuple(name.split("."))]
        assert torch.equal(value, p) and not value.requires_grad
        assert value.data_ptr() != p.data_ptr()


def test_rollout_shape_and_fitness():
    collector, _, _ = make_collector(generations=1)
    (batch,) = collect(collector)
    assert batch.batch_size == torch.Size([PSI + 1, T])
    assert batch["action", "params"].shape == (PSI + 1, T, 9)
    assert batch["action", "discrete"].shape == (PSI + 1, T)
    assert batch["next", "done"][:, -1].all() and not batch["next", "done"][:, :-1].any()
    expected = batch["next", "reward"].sum(dim=(1, 2))
    fitness = collector.population.fitness
    assert fitness.shape == (PSI + 1,) and collector.population.rated
    torch.testing.assert_close(fitness, expected, rtol=0, atol=0)
    assert fitness.isfinite().all()
    # rows play different actors: their returns are not all equal
    assert fitness.unique().numel() > 1


@pytest.mark.parametrize("generations", [0, 1, 3])
def test_generations_yields_exactly_n_batches(generations):
    collector, _, _ = make_collector(generations=generations)
    batches = collect(collector)
    assert len(batches) == generations
    assert collector.generation == generations
    for batch in batches:
        assert batch.batch_size == torch.Size([PSI + 1, T])


def test_len_is_the_number_of_generations():
    collector, _, _ = make_collector(generations=2)
    assert len(collector) == 2
    assert len(list(collector)) == 2
    empty, _, _ = make_collector(generations=0)
    assert len(empty) == 0 and collect(empty) == []
    endless, _, _ = make_collector()  # the default: no end, so no length
    with pytest.raises(RuntimeError, match="endless"):
        len(endless)


def test_a_rollout_is_a_whole_episode_however_long():
    """An episode of 130 slots (longer than the default 120) is rolled out whole, not cut short."""
    torch.manual_seed(0)
    env = RISUAVEnv(SystemConfig(n_slots=130, n_devices=3), batch_size=(PSI + 1,), seed=0)
    modules = make_pdqn_modules(env.observation_spec, env.action_spec, **SIZES)
    nets = [make_pdqn_modules(env.observation_spec, env.action_spec, **SIZES).actor.module for _ in range(PSI)]
    collector = EvolutionaryCollector(env, modules.actor, modules.critic, Population(nets, seed=0), generations=1)
    (batch,) = collect(collector)
    assert batch.shape == (PSI + 1, 130) and batch["next", "truncated"][:, -1].all()


def test_shutdown_closes_the_env_unless_told_not_to(monkeypatch):
    collector, _, _ = make_collector(generations=1)
    closed = []
    monkeypatch.setattr(collector.env, "close", lambda **kwargs: closed.append(kwargs))
    collector.shutdown(close_env=False)
    assert closed == []
    collector.shutdown()
    assert closed == [{"raise_if_closed": False}]  # closing a closed env is no error


def test_last_row_is_the_rl_actor_and_rows_are_the_individuals():
    """Without exploration the actions are the actors' own outputs on the observations: the last
    row the RL actor's, row i individual i's (the vmapped forward equals the networks one by one)."""
    collector, modules, nets = make_collector(generations=1)
    (batch,) = collect(collector)
    observation, params = batch["observation"], batch["action", "params"]
    with torch.no_grad():
        rl = modules.actor.module(observation[PSI])
        individual = [net(observation[i]) for i, net in enumerate(nets)]
    torch.testing.assert_close(params[PSI], rl, rtol=1e-5, atol=1e-5)
    for i in range(PSI):
        torch.testing.assert_close(params[i], individual[i], rtol=1e-5, atol=1e-5)
        assert not torch.allclose(params[i], rl)  # ... and not the RL actor's
    # the discrete action is the critic's argmax for those parameters
    check = batch.select("observation", ("action", "params")).clone()
    with torch.no_grad():
        modules.critic(check)
    assert torch.equal(batch["action", "discrete"], check["action_value"].argmax(-1))
    assert_td_equal(collector.population.evaluated[PSI], actor_parameters(modules.actor.module))


def test_vmapped_rollout_equals_the_actors_one_by_one():
    """The whole batched rollout equals the same env (same seed) stepped by a policy that runs
    each individual network on its own row."""
    collector, modules, nets = make_collector(generations=1)
    (batch,) = collect(collector)
    actors = [*nets, modules.actor.module]

    def one_by_one(td):
        observation = td["observation"]
        actions = torch.stack([actor(observation[i]) for i, actor in enumerate(actors)])
        return greedy_step(td, actions, modules.critic)

    with torch.no_grad():
        reference = make_env(0).rollout(10**9, one_by_one, break_when_any_done=True)
    assert reference.batch_size == batch.batch_size
    assert torch.equal(batch["action", "discrete"], reference["action", "discrete"])
    for key in ["observation", ("next", "reward"), ("next", "observation"), ("next", "energy"), ("next", "aoi")]:
        torch.testing.assert_close(batch[key], reference[key], rtol=1e-5, atol=1e-6, msg=str(key))
    # parameters in metres within [-40, 40]: float32 rounding of the vmapped forward is ~1e-5 m
    torch.testing.assert_close(batch["action", "params"], reference["action", "params"], rtol=1e-5, atol=1e-4)


def test_exploration_is_applied_after_the_greedy_choice():
    calls = []

    def exploration(td):
        calls.append(td["action", "discrete"].clone())
        td["action", "discrete"] = torch.zeros_like(td["action", "discrete"])
        return td

    collector, _, _ = make_collector(generations=1, exploration=exploration)
    (batch,) = collect(collector)
    assert len(calls) == T
    assert (batch["action", "discrete"] == 0).all()


def test_best_is_the_max_fitness_row():
    collector, modules, nets = make_collector(generations=1)
    (batch,) = collect(collector)
    population = collector.population
    row = int(batch["next", "reward"].sum(dim=(1, 2)).argmax())
    assert_td_equal(population.best, population.evaluated[row])
    # force the winner: an individual, then the RL actor
    population.rate(torch.tensor([-3.0, -1.0, -7.0, -2.0, -5.0]))
    assert_td_equal(population.best, actor_parameters(nets[1]))
    population.rate(torch.tensor([-3.0, -1.0, -7.0, -2.0, 4.0]))
    assert_td_equal(population.best, actor_parameters(modules.actor.module))
    # a copy: changing it leaves the population alone
    best = population.best
    best.apply_(lambda t: t.add_(1.0))
    assert_td_equal(population.evaluated[PSI], actor_parameters(modules.actor.module))
    # still the last candidates' best after the population evolved
    population.evolve(actor_parameters(modules.actor.module))
    assert_td_equal(population.best, actor_parameters(modules.actor.module))


def test_state_dict_round_trip_continues_identically():
    collector, modules, _ = make_collector(generations=-1)
    batches = iter(collector)
    next(batches)
    with torch.no_grad():  # a "gradient update" of the RL actor between generations
        for p in modules.actor.module.parameters():
            p.mul_(1.5)
    # through the checkpoint's safe unpickler, as train.py saves it
    stream = io.BytesIO()
    torch.save(collector.state_dict(), stream)
    stream.seek(0)
    state = torch.load(stream, weights_only=True)
    collector_env_state = collector.env.generator.get_state()
    actor, critic = copy.deepcopy(modules.actor), copy.deepcopy(modules.critic)
    expected = [next(batches), next(batches)]

    # a fresh collector with another env seed, other individuals and another GA seed
    env, _, other_nets = make_parts(seed=1)
    fresh = EvolutionaryCollector(env, actor, critic, Population(other_nets, seed=123), generations=-1)
    fresh.load_state_dict(state)
    env.generator.set_state(collector_env_state)  # the env's generator is checkpointed with the env
    assert fresh.generation == 1
    resumed = iter(fresh)
    for want in expected:
        assert_td_equal(next(resumed), want)
    assert fresh.generation == collector.generation == 3
    assert_td_equal(fresh.population.params, collector.population.params)
    assert_td_equal(fresh.population.evaluated, collector.population.evaluated)
    assert torch.equal(fresh.population.fitness, collector.population.fitness)


def test_state_dict_contents():
    collector, _, _ = make_collector(generations=1)
    collect(collector)
    state = collector.state_dict()
    assert state["generation"] == 1
    population = state["population"]
    assert torch.equal(population["fitness"], collector.population.fitness) and population["rated"]
    assert_td_equal(TensorDict(population["params"], batch_size=[PSI]), collector.population.params)
    assert torch.equal(population["generator"], collector.population.generator.get_state())


def test_seed_makes_runs_reproducible():
    a, _, _ = make_collector(generations=2)
    b, _, _ = make_collector(generations=2)
    for x, y in zip(a, b):
        assert_td_equal(x, y)
    assert_td_equal(a.population.params, b.population.params)


def test_invalid_arguments_raise():
    env, modules, nets = make_parts()
    with pytest.raises(ValueError, match="population"):
        Population(nets[:1])
    with pytest.raises(ValueError, match="population"):
        Population([])
    for batch in (PSI, PSI + 2):
        with pytest.raises(ValueError, match=rf"batch_size=\({batch},\) is invalid: allowed \({PSI + 1},\)"):
            EvolutionaryCollector(make_env(0, batch), modules.actor, modules.critic, Population(nets))
    with pytest.raises(ValueError, match="batch_size"):
        EvolutionaryCollector(
            RISUAVEnv(SystemConfig(n_slots=T, n_devices=3), batch_size=(1, PSI + 1)),
            modules.actor,
            modules.critic,
            Population(nets),
        )
    for name, bad, good in [
        ("mutation_rate", (-0.1, 1.5, float("nan")), (0.0, 1.0)),
        ("mutation_fraction", (-0.1, 1.5, float("nan")), (0.0, 1.0)),
        ("mutation_scale", (-0.1, float("nan")), (0.0, 3.0)),
    ]:
        for value in bad:
            with pytest.raises(ValueError, match=name):
                Population(nets, **{name: value})
        for value in good:  # the bounds are allowed
            Population(nets, **{name: value})
    population = Population(nets)
    with pytest.raises(RuntimeError, match="rate"):  # no fitness yet
        population.evolve(actor_parameters(modules.actor.module))
    with pytest.raises(ValueError, match="shape"):
        population.rate(torch.zeros(PSI))

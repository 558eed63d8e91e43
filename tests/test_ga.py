"""Genetic operators of Algorithm 1 (``ris_torchrl.collectors.ga``) and the GA step of the
GA population (the RL actor replaces the weakest individual)."""

import math

import pytest
import torch
from tensordict import TensorDict

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.collectors import (
    EvolutionaryCollector,
    Population,
    actor_parameters,
    crossover,
    elites,
    ga,
    mutate,
    next_generation,
    tournament,
)
from ris_torchrl.modules import make_pdqn_modules


def gen(seed=0):
    return torch.Generator().manual_seed(seed)


def population(size, seed=0, rows=(32, 16, 8)):
    """A population of ``size`` two-layer networks (nested leaves, weights and biases), entries
    drawn from N(0, 1) so that no entry is 0 and no two individuals share a row."""
    g = gen(seed)
    a, b, c = rows
    return TensorDict(
        {
            "layer0": {"weight": torch.randn(size, a, b, generator=g), "bias": torch.randn(size, a, generator=g)},
            "layer1": {"weight": torch.randn(size, c, a, generator=g), "bias": torch.randn(size, c, generator=g)},
        },
        batch_size=(size,),
    )


def leaves(td):
    return list(td.keys(True, True))


def assert_td_equal(x, y):
    assert leaves(x) == leaves(y) or set(leaves(x)) == set(leaves(y))
    for key in leaves(x):
        assert torch.equal(x[key], y[key]), key


def distinct_fitness(size, seed=0):
    """Distinct fitness values in a random order (negative, like the env's returns)."""
    return -torch.randperm(size, generator=gen(seed)).float() * 3.5 - 1.0


# --- elites -----------------------------------------------------------------------------------------
def test_elites_are_the_fittest_in_fitness_order():
    fitness = torch.tensor([-4.0, 2.0, -1.0, 7.0, 0.5])
    assert elites(fitness, 3).tolist() == [3, 1, 4]
    assert elites(fitness, 1).tolist() == [3]
    assert elites(fitness, 5).tolist() == [3, 1, 4, 2, 0]


@pytest.mark.parametrize("psi", [2, 5, 10])
def test_next_generation_keeps_the_elites_bit_for_bit(psi):
    pop = population(psi)
    fitness = distinct_fitness(psi, seed=psi)
    order = sorted(range(psi), key=lambda i: -fitness[i].item())  # fittest first
    n_elite = psi - psi // 2
    new = next_generation(pop, fitness, gen(1))  # default mutation: rate 0.9
    assert new.batch_size == torch.Size([psi])
    assert set(leaves(new)) == set(leaves(pop))
    for row, index in enumerate(order[:n_elite]):
        assert_td_equal(new[row], pop[index])
    # the input population is left untouched
    assert_td_equal(pop, population(psi))


def test_next_generation_children_cross_an_elite_with_a_tournament_winner():
    """With mutation off, child i takes each row from elite i or from tournament winner i (the
    winners replayed from the same generator, whose first draws are the tournaments)."""
    psi = 8
    pop = population(psi, rows=(64, 16, 32))
    fitness = distinct_fitness(psi, seed=3)
    order = sorted(range(psi), key=lambda i: -fitness[i].item())
    winners = tournament(fitness, psi // 2, gen(2)).tolist()
    new = next_generation(pop, fitness, gen(2), mutation_rate=0.0)
    crossed = 0
    for child_index in range(psi // 2):
        child, elite = new[psi - psi // 2 + child_index], pop[order[child_index]]
        partners = set()
        for key in leaves(pop):
            for r in range(child[key].shape[0]):
                row = child[key][r]
                if torch.equal(row, elite[key][r]):
                    continue
                owners = [i for i in range(psi) if torch.equal(row, pop[i][key][r])]
                assert len(owners) == 1, (key, r)
                partners |= set(owners)
        expected = set() if winners[child_index] == order[child_index] else {winners[child_index]}
        assert partners == expected, (child_index, partners, winners)
        crossed += bool(partners)
    assert crossed >= 2  # the children do take rows from their winners


def test_next_generation_is_deterministic_given_the_generator():
    pop, fitness = population(6), distinct_fitness(6)
    a = next_generation(pop, fitness, gen(7))
    b = next_generation(pop, fitness, gen(7))
    c = next_generation(pop, fitness, gen(8))
    assert_td_equal(a, b)
    assert any(not torch.equal(a[k], c[k]) for k in leaves(a))


# --- tournament -------------------------------------------------------------------------------------
def test_tournament_winner_is_the_fittest_entrant():
    """Entrants are drawn uniformly with replacement; replaying the generator gives them."""
    fitness = distinct_fitness(7)
    for size in (2, 3):
        winners = tournament(fitness, 500, gen(11), size=size)
        entrants = torch.randint(fitness.numel(), (500, size), generator=gen(11))
        assert winners.shape == (500,) and winners.dtype == torch.int64
        assert torch.equal(fitness[winners], fitness[entrants].max(1).values)
        assert (winners[:, None] == entrants).any(1).all()


def test_tournament_prefers_the_fitter_statistically():
    """Size-2 tournament with replacement: the individual of rank r (0 = weakest) among n wins
    with probability (2r + 1) / n^2 (the weakest only when drawn twice)."""
    n, draws = 5, 40_000
    fitness = distinct_fitness(n, seed=4)
    winners = tournament(fitness, draws, gen(5))
    rank = fitness.argsort().argsort()  # rank[i] = number of individuals less fit than i
    freq = torch.bincount(rank[winners], minlength=n).double() / draws
    expected = torch.tensor([(2 * r + 1) / n**2 for r in range(n)], dtype=torch.double)
    tolerance = 5 * torch.sqrt(expected * (1 - expected) / draws)
    assert ((freq - expected).abs() <= tolerance).all(), (freq, expected)
    assert (freq.diff() > 0).all()  # fitter individuals win strictly more often
    assert fitness[winners].mean() > fitness.mean()  # selection pressure


def test_tournament_extremes():
    fitness = distinct_fitness(6, seed=1)
    best = fitness.argmax()
    # a huge tournament is (almost surely) won by the best
    assert (tournament(fitness, 200, gen(0), size=128) == best).all()
    # a size-1 tournament is uniform selection
    freq = torch.bincount(tournament(fitness, 30_000, gen(0), size=1), minlength=6).double() / 30_000
    assert (freq - 1 / 6).abs().max() < 5 * math.sqrt(1 / 6 * 5 / 6 / 30_000)
    # deterministic given the generator
    assert torch.equal(tournament(fitness, 100, gen(3)), tournament(fitness, 100, gen(3)))


# --- crossover --------------------------------------------------------------------------------------
def test_crossover_takes_each_row_from_one_parent():
    psi = 8
    a, b = population(psi, seed=1, rows=(128, 32, 16)), population(psi, seed=2, rows=(128, 32, 16))
    children = crossover(a, b, gen(3))
    assert children.batch_size == torch.Size([psi]) and set(leaves(children)) == set(leaves(a))
    from_a = total = 0
    for key in leaves(a):
        x, y, c = a[key], b[key], children[key]
        assert c.shape == x.shape
        # a row (of a weight) or an entry (of a bias) comes whole from one parent
        rows_a = (c == x).flatten(2).all(-1) if c.dim() > 2 else (c == x)
        rows_b = (c == y).flatten(2).all(-1) if c.dim() > 2 else (c == y)
        assert (rows_a ^ rows_b).all(), key  # exactly one parent (the parents differ everywhere)
        from_a += rows_a.sum().item()
        total += rows_a.numel()
        # each individual gets rows from both of its parents
        assert rows_a.any(1).all() and rows_b.any(1).all(), key
    # each row from a with probability 1/2
    assert abs(from_a / total - 0.5) < 5 * math.sqrt(0.25 / total), from_a / total


def test_crossover_pairs_parents_by_index_and_is_deterministic():
    a, b = population(4, seed=1), population(4, seed=2)
    children = crossover(a, b, gen(0))
    for i in range(4):
        for key in leaves(a):
            c, x, y = children[key][i], a[key][i], b[key][i]
            rows = c.shape[0]
            for r in range(rows):
                assert torch.equal(c[r], x[r]) or torch.equal(c[r], y[r])
    assert_td_equal(children, crossover(a, b, gen(0)))
    assert_td_equal(crossover(a, a.clone(), gen(5)), a)  # identical parents: the parent
    assert_td_equal(a, population(4, seed=1))  # the parents are not modified


# --- mutation ---------------------------------------------------------------------------------------
def test_mutation_touches_about_rate_of_the_individuals():
    size, rate, fraction, scale = 2000, 0.9, 0.1, 0.1
    pop = population(size, seed=0, rows=(20, 10, 10))  # 430 entries per individual
    new, mask = mutate(pop, rate, scale, fraction, gen(1))
    assert mask.shape == (size,) and mask.dtype == torch.bool
    assert abs(mask.float().mean().item() - rate) < 5 * math.sqrt(rate * (1 - rate) / size)
    changed_entries = torch.cat([(new[k] != pop[k]).flatten(1) for k in leaves(pop)], 1)
    # the mask is exactly the set of individuals that changed
    assert torch.equal(changed_entries.any(1), mask)
    for key in leaves(pop):  # the others are bit-for-bit unchanged
        assert torch.equal(new[key][~mask], pop[key][~mask])
    # about `fraction` of a mutated individual's entries change
    per_individual = changed_entries[mask].double().mean(1)
    assert abs(per_individual.mean().item() - fraction) < 0.005
    assert per_individual.min() > 0.02 and per_individual.max() < 0.2
    # relative Gaussian noise of standard deviation `scale` |w|
    relative = torch.cat([((new[k] - pop[k]) / pop[k].abs()).flatten(1) for k in leaves(pop)], 1)
    relative = relative[changed_entries]
    assert abs(relative.std().item() - scale) < 0.005
    assert abs(relative.mean().item()) < 0.005


def test_mutation_rate_zero_and_one():
    pop = population(300)
    new, mask = mutate(pop, 0.0, 0.1, 0.1, gen(0))
    assert not mask.any()
    assert_td_equal(new, pop)
    new, mask = mutate(pop, 1.0, 0.1, 0.5, gen(0))
    assert mask.all()
    for key in leaves(pop):
        assert (new[key] != pop[key]).flatten(1).any(1).all()


def test_mutation_is_deterministic_and_leaves_the_input_alone():
    pop = population(50)
    a, mask_a = mutate(pop, 0.5, 0.1, 0.1, gen(9))
    b, mask_b = mutate(pop, 0.5, 0.1, 0.1, gen(9))
    assert torch.equal(mask_a, mask_b)
    assert_td_equal(a, b)
    assert_td_equal(pop, population(50))


# --- the RL actor replaces the weakest (Population.evolve) ----------------------------------------
PSI = 4


def make_collector(seed=0, **kwargs):
    torch.manual_seed(seed)
    env = RISUAVEnv(SystemConfig(n_slots=10, n_devices=3), batch_size=(PSI + 1,), seed=seed)
    sizes = dict(actor_hidden_sizes=(16,), critic_hidden_sizes=(16,))
    modules = make_pdqn_modules(env.observation_spec, env.action_spec, **sizes)
    nets = [make_pdqn_modules(env.observation_spec, env.action_spec, **sizes).actor.module for _ in range(PSI)]
    population = Population(nets, seed=seed, **kwargs)
    return EvolutionaryCollector(env, modules.actor, modules.critic, population, generations=2), modules


@pytest.fixture
def recorder(monkeypatch):
    """Replaces the population's ``next_generation`` by one that records its inputs and returns the
    population unchanged."""
    calls = []

    def record(population, fitness, generator, **kwargs):
        calls.append(dict(population=population.clone(), fitness=fitness.clone(), kwargs=kwargs))
        return population.clone()

    monkeypatch.setattr(ga, "next_generation", record)
    return calls


def test_rl_actor_replaces_exactly_the_weakest(recorder):
    collector, modules = make_collector(mutation_rate=0.7, mutation_scale=0.2, mutation_fraction=0.3)
    population = collector.population
    before = population.params.clone()
    rl = actor_parameters(modules.actor.module)
    population.rate(torch.tensor([-5.0, -9.0, -1.0, -3.0, -2.0]))  # weakest: 1; RL actor: -2
    population.evolve(rl)
    (call,) = recorder
    for i in range(PSI):
        assert_td_equal(call["population"][i], rl if i == 1 else before[i])
    assert torch.equal(call["fitness"], torch.tensor([-5.0, -2.0, -1.0, -3.0]))
    assert call["kwargs"] == dict(mutation_rate=0.7, mutation_scale=0.2, mutation_fraction=0.3)
    assert not population.rated  # the rollout's fitness is used once


def test_rl_actor_replaces_the_weakest_after_its_updates(recorder):
    """In the loop: the RL actor as trained between two generations enters the population."""
    collector, modules = make_collector()
    batches = iter(collector)
    next(batches)
    assert not recorder  # no GA step before the first rollout
    first_population = collector.population.params.clone()
    with torch.no_grad():  # a "gradient update" of the RL actor
        for p in modules.actor.module.parameters():
            p.add_(0.5)
    trained = actor_parameters(modules.actor.module)
    collector.population.rate(torch.tensor([-1.0, -2.0, -8.0, -4.0, -3.0]))  # weakest: 2
    next(batches)
    (call,) = recorder
    for i in range(PSI):
        assert_td_equal(call["population"][i], trained if i == 2 else first_population[i])
    assert torch.equal(call["fitness"], torch.tensor([-1.0, -2.0, -3.0, -4.0]))
    assert_td_equal(collector.population.evaluated[PSI], trained)  # and it plays the next rollout itself


def test_fittest_rl_actor_becomes_the_first_elite():
    collector, modules = make_collector()
    population = collector.population
    before = population.params.clone()
    population.rate(torch.tensor([-5.0, -9.0, -1.0, -3.0, 0.0]))  # RL actor fittest, replaces 1
    population.evolve(actor_parameters(modules.actor.module))
    assert population.params.batch_size == torch.Size([PSI])
    assert_td_equal(population.params[0], actor_parameters(modules.actor.module))
    assert_td_equal(population.params[1], before[2])  # then the fittest individual


def test_population_of_two_is_the_smallest_and_evolves_only_once_rated():
    """Two individuals are allowed (one elite, one child), one is not; ``evolve`` refuses a fresh
    or re-proposed generation until ``rate`` has recorded its fitness."""
    nets = [torch.nn.Linear(3, 2) for _ in range(3)]
    with pytest.raises(ValueError, match="population has 1 individuals: allowed >= 2"):
        Population(nets[:1])
    population = Population(nets[:2], seed=0)
    rl_actor = actor_parameters(nets[2])
    with pytest.raises(RuntimeError, match="call rate\\(\\) first"):
        population.evolve(rl_actor)  # nothing rated yet
    population.candidates(rl_actor)
    population.rate(torch.tensor([1.0, 2.0, 3.0]))
    population.evolve(rl_actor)
    with pytest.raises(RuntimeError, match="call rate\\(\\) first"):
        population.evolve(rl_actor)  # its fitness was used
    population.candidates(rl_actor)
    population.rate(torch.tensor([1.0, 2.0, 3.0]))
    population.candidates(rl_actor)  # new candidates: the old fitness is not theirs
    with pytest.raises(RuntimeError, match="call rate\\(\\) first"):
        population.evolve(rl_actor)


def test_the_ga_defaults_are_the_shipped_config():
    """`Population` and `next_generation` used without the CLI take the values ``algo=ipdqn`` ships."""
    import inspect
    from pathlib import Path

    from omegaconf import OmegaConf

    import ris_torchrl

    shipped = OmegaConf.load(Path(ris_torchrl.__file__).parent / "conf" / "algo" / "ipdqn.yaml")
    for function in (Population.__init__, ga.next_generation):
        defaults = {
            k: p.default for k, p in inspect.signature(function).parameters.items() if k.startswith("mutation_")
        }
        assert defaults == {k: shipped[k] for k in ("mutation_rate", "mutation_scale", "mutation_fraction")}

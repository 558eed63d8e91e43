"""Genetic operators on a population of actor parameters stacked in one TensorDict (Algorithm 1).

A population is a TensorDict of batch size (psi,) whose leaves are the stacked parameters of psi
networks of one architecture. Every operator is vectorised over the population and draws its
randomness from an explicit ``torch.Generator``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase


def elites(fitness: torch.Tensor, count: int) -> torch.Tensor:
    """Indices of the ``count`` fittest individuals, fittest first (Step 3)."""
    return fitness.argsort(descending=True)[:count]


def tournament(fitness: torch.Tensor, count: int, generator: torch.Generator, size: int = 2) -> torch.Tensor:
    """``count`` winners of tournaments among ``size`` individuals drawn uniformly (Step 4)."""
    entrants = torch.randint(fitness.numel(), (count, size), generator=generator, device=fitness.device)
    return entrants.gather(1, fitness[entrants].argmax(1, keepdim=True)).squeeze(1)


def crossover(parents_a: TensorDictBase, parents_b: TensorDictBase, generator: torch.Generator) -> TensorDictBase:
    """Children taking each row of every weight (each entry of a bias) from ``a`` or ``b`` with
    probability 1/2 (Step 5); ``a`` and ``b`` are paired populations of equal size."""

    def mix(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        rows = torch.rand(a.shape[:2], generator=generator, device=a.device) < 0.5
        return torch.where(rows.view(*rows.shape, *(1,) * (a.dim() - 2)), a, b)

    return parents_a.apply(mix, parents_b)


def mutate(
    population: TensorDictBase, rate: float, scale: float, fraction: float, generator: torch.Generator
) -> tuple[TensorDictBase, torch.Tensor]:
    """Mutate each individual with probability ``rate`` (Step 6): a random ``fraction`` of its
    entries w gets Gaussian noise of standard deviation ``scale`` |w| (relative, as in ERL).

    Returns the new population and the boolean mask of the mutated individuals.
    """
    size = population.batch_size[0]
    device = next(iter(population.values(True, True))).device
    chosen = torch.rand(size, generator=generator, device=device) < rate

    def perturb(w: torch.Tensor) -> torch.Tensor:
        hit = torch.rand(w.shape, generator=generator, device=w.device) < fraction
        hit &= chosen.view(size, *(1,) * (w.dim() - 1))
        noise = torch.randn(w.shape, generator=generator, device=w.device) * scale * w.abs()
        return torch.where(hit, w + noise, w)

    return population.apply(perturb), chosen


def next_generation(
    population: TensorDictBase,
    fitness: torch.Tensor,
    generator: torch.Generator,
    *,
    mutation_rate: float = 0.9,
    mutation_scale: float = 0.1,
    mutation_fraction: float = 0.1,
) -> TensorDictBase:
    """One GA step of Algorithm 1: the top psi/2 survive unchanged; psi/2 tournament winners are
    crossed with the elites (elite i with winner i) and the children are mutated."""
    size = population.batch_size[0]
    n_elite = size - size // 2
    elite = elites(fitness, n_elite)
    winners = tournament(fitness, size // 2, generator)
    children = crossover(population[elite[: size // 2]], population[winners], generator)
    children, _ = mutate(children, mutation_rate, mutation_scale, mutation_fraction, generator)
    return torch.cat([population[elite], children], 0)

"""Collectors: the evolutionary (GA population) collector of AO-IPDQN and its genetic operators."""

from .evolutionary import EvolutionaryCollector, actor_parameters
from .ga import crossover, elites, mutate, next_generation, tournament

__all__ = ["EvolutionaryCollector", "actor_parameters", "crossover", "elites", "mutate", "next_generation",
           "tournament"]

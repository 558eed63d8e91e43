"""The GA population of AO-IPDQN, its genetic operators and the collector that rolls it out;
the episode collector of the other learners."""

from .episodes import episodes_collector
from .evolutionary import EvolutionaryCollector
from .ga import crossover, elites, mutate, next_generation, tournament
from .population import Population, actor_parameters

__all__ = [
    "EvolutionaryCollector",
    "episodes_collector",
    "Population",
    "actor_parameters",
    "crossover",
    "elites",
    "mutate",
    "next_generation",
    "tournament",
]

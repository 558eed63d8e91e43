"""The GA population of AO-IPDQN: psi actors' parameters stacked in one TensorDict, their fitness
and one evolution step per generation (Algorithm 1)."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDict, TensorDictBase
from torch import nn

from . import ga


def actor_parameters(net: nn.Module) -> TensorDict:
    """The parameters (not the buffers) of ``net`` as a nested TensorDict, detached copies."""
    params = TensorDict.from_module(net)
    buffers = [tuple(name.split(".")) for name, _ in net.named_buffers()]
    return params.exclude(*buffers).detach().clone()


class Population:
    """psi actors of one architecture, and the fitness of the last generation's rollout.

    A generation rolls out the `candidates` (the psi individuals, then the RL actor; e.g. with
    `EvolutionaryCollector`) and records each one's episode return with `rate`. `evolve` then
    puts the RL actor, as trained meanwhile, in place of the weakest individual (with the RL
    actor's fitness) and makes the next population with `ga.next_generation`.

    Args:
        networks: psi >= 2 networks of the actor's architecture (their parameters are copied).
        mutation_rate: probability that an offspring is mutated (Step 6).
        mutation_scale: relative standard deviation of the mutation noise.
        mutation_fraction: fraction of a mutated individual's entries that change.
        seed: seed of the GA's generator (None: a random seed).
        device: where the parameters live.

    Examples:
        >>> population = Population([make_pdqn_modules(obs_spec, act_spec).actor.module for _ in range(10)], seed=0)
        >>> candidates = population.candidates(actor_parameters(rl_actor))  # batch (11,), RL actor last
        >>> population.rate(returns)  # (11,) episode returns of a rollout of the candidates
        >>> population.evolve(actor_parameters(rl_actor))  # the RL actor replaces the weakest, one GA step
        >>> best = population.best  # parameters of the fittest candidate
    """

    def __init__(
        self,
        networks: Sequence[nn.Module],
        *,
        mutation_rate: float = 0.9,
        mutation_scale: float = 0.1,
        mutation_fraction: float = 0.1,
        seed: int | None = None,
        device: torch.device | str = "cpu",
    ):
        if len(networks) < 2:
            raise ValueError(f"population has {len(networks)} individuals: allowed >= 2")
        if not 0 <= mutation_rate <= 1:
            raise ValueError(f"mutation_rate={mutation_rate} is invalid: allowed [0, 1]")
        if not 0 <= mutation_fraction <= 1:
            raise ValueError(f"mutation_fraction={mutation_fraction} is invalid: allowed [0, 1]")
        if not mutation_scale >= 0:
            raise ValueError(f"mutation_scale={mutation_scale} is invalid: allowed >= 0")
        self.mutation = dict(
            mutation_rate=mutation_rate, mutation_scale=mutation_scale, mutation_fraction=mutation_fraction
        )
        self.params = torch.stack([actor_parameters(net) for net in networks]).to(device)
        self.evaluated = torch.cat([self.params, self.params[:1]])  # the last rollout's candidates
        self.fitness = torch.full((len(networks) + 1,), float("nan"), device=device)
        self.rated = False  # the fitness is recorded and no evolve() has used it yet
        self.generator = torch.Generator(device=device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)

    def __len__(self) -> int:
        return self.params.batch_size[0]

    def candidates(self, rl_actor: TensorDictBase) -> TensorDictBase:
        """The psi individuals, then ``rl_actor``'s parameters: batch (psi + 1,), to roll out."""
        self.evaluated = torch.cat([self.params, rl_actor.unsqueeze(0).to(self.params.device)])
        self.fitness = torch.full_like(self.fitness, float("nan"))
        self.rated = False
        return self.evaluated

    def rate(self, fitness: torch.Tensor) -> None:
        """Record the episode return of each candidate (shape (psi + 1,), the RL actor last)."""
        if fitness.shape != self.fitness.shape:
            raise ValueError(f"fitness has shape {tuple(fitness.shape)}: allowed {tuple(self.fitness.shape)}")
        self.fitness = fitness.detach().clone()
        self.rated = True

    def evolve(self, rl_actor: TensorDictBase) -> None:
        """The RL actor (``rl_actor``'s parameters) replaces the weakest individual, with the RL
        actor's fitness, then one GA step (Algorithm 1). Needs a rated generation."""
        if not self.rated:
            raise RuntimeError("evolve() needs the fitness of the last candidates: call rate() first")
        psi = len(self)
        fitness = self.fitness[:psi].clone()
        weakest = fitness.argmin()
        self.params[weakest] = rl_actor.to(self.params.device)
        fitness[weakest] = self.fitness[psi]
        self.params = ga.next_generation(self.params, fitness, self.generator, **self.mutation)
        self.rated = False

    @property
    def best(self) -> TensorDictBase:
        """Parameters of the fittest of the last candidates (the RL actor included)."""
        return self.evaluated[int(self.fitness.nan_to_num(float("-inf")).argmax())].clone()

    def state_dict(self) -> dict:
        """Individuals, last candidates and fitness, and the GA generator's state."""
        return {
            "params": self.params.to_dict(),
            "evaluated": self.evaluated.to_dict(),
            "fitness": self.fitness,
            "rated": self.rated,
            "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore a `state_dict`."""
        device, psi = self.params.device, len(self)
        self.params = TensorDict(state["params"], batch_size=[psi]).to(device)
        self.evaluated = TensorDict(state["evaluated"], batch_size=[psi + 1]).to(device)
        self.fitness = state["fitness"].to(device)
        self.rated = state["rated"]
        self.generator.set_state(state["generator"])

"""The evolutionary collector of AO-IPDQN: a GA population of actors rolled out as one batch."""

from __future__ import annotations

import copy
from collections import OrderedDict
from collections.abc import Iterator, Sequence

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torch import nn
from torchrl.collectors import BaseCollector
from torchrl.envs import EnvBase

from .ga import next_generation


def actor_parameters(net: nn.Module) -> TensorDict:
    """The parameters (not the buffers) of ``net`` as a nested TensorDict, detached copies."""
    params = TensorDict.from_module(net)
    buffers = [tuple(name.split(".")) for name, _ in net.named_buffers()]
    return params.exclude(*buffers).detach().clone()


class EvolutionaryCollector(BaseCollector):
    """Rolls out a GA population of parameter actors and the RL actor together (Algorithms 1-2).

    Each generation runs one episode of every individual and of the RL actor in one batched env
    of batch size (psi + 1,): the actors run as one ``torch.vmap`` forward over the stacked
    parameters, the shared ``critic`` picks the discrete action (Eq. 30), and ``exploration``
    (e.g. `HybridEGreedyModule`) perturbs the action. It then yields
    the rollout, of shape (psi + 1, T), whose last row is the RL actor, with ``fitness`` holding
    each row's episode return. Before the next rollout, the RL actor (as trained meanwhile)
    replaces the weakest individual and the GA makes the next generation
    (`next_generation`).

    Args:
        env: an env of batch size (psi + 1,) with the hybrid action layout.
        actor: the RL parameter actor (a ``TensorDictModule`` over a plain ``nn.Module``).
        critic: the shared critic writing K values to ``action_value_key``.
        population: psi networks of the actor's architecture (their parameters are copied).
        generations: number of generations to yield (-1: endless).
        exploration: optional module applied after the greedy choice.
        mutation_rate: probability that an offspring is mutated (Step 6).
        mutation_scale: relative standard deviation of the mutation noise.
        mutation_fraction: fraction of a mutated individual's entries that change.
        action_key: root key of the hybrid action.
        action_value_key: key of the critic's K values.
        seed: seed of the GA's generator.
    """

    trajs_per_batch = None

    def __init__(self, env: EnvBase, actor: TensorDictModule, critic: TensorDictModule,
                 population: Sequence[nn.Module], *, generations: int = -1,
                 exploration: TensorDictModuleBase | None = None, mutation_rate: float = 0.9,
                 mutation_scale: float = 0.1, mutation_fraction: float = 0.1,
                 action_key: str = "action", action_value_key: str = "action_value", seed: int | None = None):
        super().__init__()
        psi = len(population)
        if psi < 2:
            raise ValueError(f"population has {psi} individuals: allowed >= 2")
        if env.batch_size != torch.Size([psi + 1]):
            raise ValueError(f"env.batch_size={tuple(env.batch_size)} is invalid: allowed ({psi + 1},) "
                             "(the population plus the RL actor)")
        if not 0 <= mutation_rate <= 1:
            raise ValueError(f"mutation_rate={mutation_rate} is invalid: allowed [0, 1]")
        self.env, self.actor, self.critic, self.exploration = env, actor, critic, exploration
        self.params_key, self.discrete_key = (action_key, "params"), (action_key, "discrete")
        self.action_value_key = action_value_key
        self.generations = generations
        self.mutation = dict(mutation_rate=mutation_rate, mutation_scale=mutation_scale,
                             mutation_fraction=mutation_fraction)
        self.population = torch.stack([actor_parameters(net) for net in population]).to(env.device)
        self.fitness = torch.full((psi + 1,), float("nan"), device=env.device)
        self.evaluated = torch.cat([self.population, self.population[:1]])  # the last rollout's actors
        self.generation = 0  # rollouts yielded so far
        self.generator = torch.Generator(device=env.device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)
        self._net = copy.deepcopy(actor.module)  # the stateless copy the vmapped forward runs on

    # --- the batched population policy ---------------------------------------------------------
    def _actor_forward(self, params: TensorDictBase, observation: torch.Tensor) -> torch.Tensor:
        with params.to_module(self._net):
            return self._net(observation)

    def _policy(self, params: TensorDictBase, tensordict: TensorDictBase) -> TensorDictBase:
        observation = tensordict.get(self.actor.in_keys[0])
        tensordict.set(self.params_key, torch.vmap(self._actor_forward)(params, observation))
        self.critic(tensordict)
        tensordict.set(self.discrete_key, tensordict.get(self.action_value_key).argmax(-1))
        return self.exploration(tensordict) if self.exploration is not None else tensordict

    def rollout(self, params: TensorDictBase) -> TensorDictBase:
        """One episode of each stacked actor in ``params`` (batch (psi + 1,)), without gradients."""
        with torch.no_grad():
            return self.env.rollout(10**9, lambda td: self._policy(params, td), break_when_any_done=True)

    # --- BaseCollector --------------------------------------------------------------------------------
    def iterator(self) -> Iterator[TensorDictBase]:
        """Yield one generation's rollout (population, envs, T) after evolving the previous one."""
        while self.generations < 0 or self.generation < self.generations:
            if not self.fitness.isnan().any():  # the last rollout has not been used by the GA yet
                self.evolve()
            self.evaluated = torch.cat([self.population, actor_parameters(self.actor.module).unsqueeze(0)])
            batch = self.rollout(self.evaluated)
            self.fitness = batch["next", "reward"].sum(dim=(1, 2))
            self.generation += 1
            yield batch

    def __len__(self) -> int:
        if self.generations < 0:
            raise RuntimeError("an endless EvolutionaryCollector (generations=-1) has no length")
        return self.generations

    def evolve(self) -> None:
        """The RL actor replaces the weakest individual, then one GA step (Algorithm 1).

        Runs at the start of the next generation, so that the RL actor has had its gradient
        updates and a checkpoint taken between generations resumes exactly."""
        psi = self.population.batch_size[0]
        fitness = self.fitness[:psi].clone()
        weakest = fitness.argmin()
        self.population[weakest] = actor_parameters(self.actor.module)
        fitness[weakest] = self.fitness[psi]
        self.population = next_generation(self.population, fitness, self.generator, **self.mutation)
        self.fitness = torch.full_like(self.fitness, float("nan"))

    @property
    def best(self) -> TensorDictBase:
        """Parameters of the fittest actor of the last rollout (the RL actor included)."""
        return self.evaluated[int(self.fitness.nan_to_num(float("-inf")).argmax())].clone()

    def shutdown(self, timeout: float | None = None, close_env: bool = True, raise_on_error: bool = True) -> None:
        """Close the environment (``close_env``)."""
        if close_env and not self.env.is_closed:
            self.env.close(raise_if_closed=False)

    def set_seed(self, seed: int, static_seed: bool = False) -> int:
        """Seed the GA's generator and the environment; returns the env's next seed."""
        self.generator.manual_seed(seed)
        return self.env.set_seed(seed, static_seed=static_seed)

    def state_dict(self) -> OrderedDict:
        """Population, last fitness and actors, generation counter and the generators' states."""
        env_generator = getattr(self.env, "generator", None)
        return OrderedDict(population=self.population.to_dict(), evaluated=self.evaluated.to_dict(),
                           fitness=self.fitness, generation=self.generation,
                           generator=self.generator.get_state(),
                           env_generator=None if env_generator is None else env_generator.get_state())

    def load_state_dict(self, state_dict: OrderedDict) -> None:
        """Restore a `state_dict` (population, fitness, generation, generators)."""
        batch = self.population.batch_size
        self.population = TensorDict(state_dict["population"], batch_size=batch).to(self.env.device)
        self.evaluated = TensorDict(state_dict["evaluated"], batch_size=[batch[0] + 1]).to(self.env.device)
        self.fitness = state_dict["fitness"]
        self.generation = state_dict["generation"]
        self.generator.set_state(state_dict["generator"])
        if state_dict.get("env_generator") is not None:
            self.env.generator.set_state(state_dict["env_generator"])

"""The evolutionary collector of AO-IPDQN: a GA population of actors rolled out as one batch."""

from __future__ import annotations

import copy
from collections import OrderedDict
from collections.abc import Iterator

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torchrl.collectors import BaseCollector
from torchrl.envs import EnvBase

from .population import Population, actor_parameters


class EvolutionaryCollector(BaseCollector):
    """Rolls out a GA `Population` and the RL actor together, one generation per batch (Algorithms 1-2).

    Each generation runs one episode of every individual and of the RL actor in one batched env
    of batch size (psi + 1,): the actors run as one ``torch.vmap`` forward over the stacked
    parameters (`Population.candidates`), the shared ``critic`` picks the discrete action
    (Eq. 30), and ``exploration`` (e.g. `HybridEGreedyModule`) perturbs the action. The rollout,
    of shape (psi + 1, T), whose last row is the RL actor, is yielded after its episode returns
    are recorded as the population's fitness (`Population.rate`). Before the next rollout the
    population evolves (`Population.evolve`) with the RL actor as trained meanwhile, so that a
    checkpoint taken between two generations resumes exactly.

    Args:
        env: an env of batch size (psi + 1,) with the hybrid action layout.
        actor: the RL parameter actor (a ``TensorDictModule`` over a plain ``nn.Module``).
        critic: the shared critic writing K values to ``action_value_key``.
        population: the GA population (psi actors of the actor's architecture).
        generations: number of generations to yield (-1: endless).
        exploration: optional module applied after the greedy choice.
        action_key: root key of the hybrid action.
        action_value_key: key of the critic's K values.

    Examples:
        >>> collector = EvolutionaryCollector(env, modules.actor, modules.critic, Population(nets), generations=5)
        >>> for batch in collector:  # (psi + 1, T) per generation, the RL actor last
        ...     learner.store(batch)
        ...     learner.learn(100)
        >>> collector.population.best  # the fittest actor of the last generation
    """

    trajs_per_batch = None

    def __init__(
        self,
        env: EnvBase,
        actor: TensorDictModule,
        critic: TensorDictModule,
        population: Population,
        *,
        generations: int = -1,
        exploration: TensorDictModuleBase | None = None,
        action_key: str = "action",
        action_value_key: str = "action_value",
    ):
        super().__init__()
        psi = len(population)
        if env.batch_size != torch.Size([psi + 1]):
            raise ValueError(
                f"env.batch_size={tuple(env.batch_size)} is invalid: allowed ({psi + 1},) "
                "(the population plus the RL actor)"
            )
        self.env, self.actor, self.critic, self.exploration = env, actor, critic, exploration
        self.population = population
        self.params_key, self.discrete_key = (action_key, "params"), (action_key, "discrete")
        self.action_value_key = action_value_key
        self.generations = generations
        self.generation = 0  # rollouts yielded so far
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
        """Yield one generation's rollout (psi + 1, T) after evolving the previous generation."""
        while self.generations < 0 or self.generation < self.generations:
            if self.population.rated:  # the last rollout has not been used by the GA yet
                self.population.evolve(actor_parameters(self.actor.module))
            batch = self.rollout(self.population.candidates(actor_parameters(self.actor.module)))
            self.population.rate(batch["next", "reward"].sum(dim=(1, 2)))
            self.generation += 1
            yield batch

    def __len__(self) -> int:
        if self.generations < 0:
            raise RuntimeError("an endless EvolutionaryCollector (generations=-1) has no length")
        return self.generations

    def shutdown(self, timeout: float | None = None, close_env: bool = True, raise_on_error: bool = True) -> None:
        """Close the environment (``close_env``)."""
        if close_env:
            self.env.close(raise_if_closed=False)

    def set_seed(self, seed: int, static_seed: bool = False) -> int:
        """Seed the environment; returns its next seed (the GA's generator is the population's)."""
        return self.env.set_seed(seed, static_seed=static_seed)

    def state_dict(self) -> OrderedDict:
        """The generation counter and the population (the env's generator is the env's own)."""
        return OrderedDict(generation=self.generation, population=self.population.state_dict())

    def load_state_dict(self, state_dict: OrderedDict) -> None:
        """Restore a `state_dict`."""
        self.generation = state_dict["generation"]
        self.population.load_state_dict(state_dict["population"])

"""``algo.*`` of the off-policy learners (P-DQN, MP-DQN, P-DDPG, DQN, with or without a GA
population): types and ranges, the schema of ``conf/algo/ipdqn.yaml`` and the YAMLs over it."""

from __future__ import annotations

from dataclasses import dataclass

from ..rules import BOOLEAN, GAMMA, GRAD_CLIP, HIDDEN_SIZES, REWARD_SCALE, integer, nullable, number, one_of, setting
from ..schemas import MethodSettings


@dataclass
class OffPolicySettings(MethodSettings):
    """``algo.*`` of the off-policy learners (``conf/algo/ipdqn.yaml`` and the YAMLs over it): types and ranges."""

    kind: str = setting(one_of("pdqn", "pddpg", "dqn"))
    population: int = setting(((lambda v: v == 0 or integer(2, 4096)[0](v)), "0 (no GA) or an integer in [2, 4096]"))
    prioritized: bool = setting(BOOLEAN)
    multipass: bool = setting(BOOLEAN)
    actor_lr: float = setting(number(0))
    critic_lr: float = setting(number(0, low_open=True))
    hidden_sizes: list[int] = setting(HIDDEN_SIZES)
    gamma: float = setting(GAMMA)
    n_steps: int = setting(integer(1, 1024))
    reward_scale: float = setting(REWARD_SCALE)
    aoi_shaping: bool = setting(BOOLEAN)
    tau: float = setting(number(0, 1, low_open=True))
    alpha: float = setting(number(0))
    beta: float = setting(number(0, 1))
    eps_init: float = setting(number(0, 1))
    eps_end: float = setting(number(0, 1))
    param_noise_std: float = setting(number(0))
    explore_params: str = setting(one_of("actor", "uniform"))
    initial_delta: float | None = setting(nullable(number(0)))
    population_init_std: float = setting(number(0, low_open=True))
    mutation_rate: float = setting(number(0, 1))
    mutation_scale: float = setting(number(0))
    mutation_fraction: float = setting(number(0, 1))
    grad_clip: float = setting(GRAD_CLIP)
    inverting_gradients: bool = setting(BOOLEAN)
    actor_trains: str = setting(one_of("charge", "all"))
    actor_blocks: str = setting(one_of("all", "taken"))

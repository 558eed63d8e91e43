"""``algo.*`` of hybrid PPO (``conf/algo/hppo.yaml`` and the YAMLs over it): types and ranges."""

from __future__ import annotations

from dataclasses import dataclass

from ..checkpoint import CHECKPOINT_NAME, holds_run
from ..envs.config import PHASE_CONTROLLERS
from ..rules import (
    BIG,
    BOOLEAN,
    GAMMA,
    GRAD_CLIP,
    HIDDEN_SIZES,
    REWARD_SCALE,
    integer,
    integer_range,
    nullable,
    number,
    one_of,
    setting,
)
from ..schemas import MethodSettings

TRAINED_RUN = (
    holds_run,
    f"a trained run's directory (with its {CHECKPOINT_NAME}) of the same network",
)


@dataclass
class HybridPPOSettings(MethodSettings):
    """``algo.*`` of hybrid PPO (``conf/algo/hppo.yaml`` and the YAMLs over it): types and ranges."""

    action: str = setting(one_of("hybrid", "candidates"))
    greedy_prior: float = setting(number(-BIG, BIG))
    train_phase: str | None = setting(nullable(one_of(*PHASE_CONTROLLERS)))
    network: str = setting(one_of("mlp", "attention"))
    hidden_sizes: list[int] = setting(HIDDEN_SIZES)
    obs_norm: bool = setting(BOOLEAN, absent=False)
    train_devices: list[int] | None = setting(nullable(integer_range(1, 4096)), absent=None)
    embed_dim: int = setting(integer(1, 4096))
    heads: int = setting(integer(1, 64))
    attention_layers: int = setting(integer(1, 16))
    value_dim: int = setting(integer(1, 4096))
    value_layers: int = setting(integer(1, 8))
    init_std: float = setting(number(0, low_open=True))
    lr: float = setting(number(0))
    anneal_lr: bool = setting(BOOLEAN)
    epochs: int = setting(integer(1, 1000))
    minibatch_size: int = setting(integer(1))
    clip_epsilon: float = setting(number(0, 1, low_open=True))
    entropy_coeff: float = setting(number(0))
    param_entropy_coeff: float = setting(number(0))
    critic_coeff: float = setting(number(0))
    grad_clip: float = setting(GRAD_CLIP)
    gamma: float = setting(GAMMA)
    lmbda: float = setting(number(0, 1))
    reward_scale: float = setting(REWARD_SCALE)
    aoi_shaping: bool = setting(BOOLEAN)
    init_from: str | None = setting(nullable(TRAINED_RUN), absent=None)

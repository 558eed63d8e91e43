"""Validation of ``ris-train``'s ``algo.*``, ``trainer.*`` and top-level settings before a run
starts: a bad value raises one ``ValueError`` naming the key, the value and the allowed range
(the model's own ``env.*`` fields are validated by `SystemConfig`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from omegaconf import DictConfig, OmegaConf

from .envs.config import PHASE_CONTROLLERS
from .policies.heuristics import GREEDY_SCHEDULES
from .policies.rollout import ROLLOUT_SCORES
from .scenarios import SCENARIO_NAMES


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def integer(low: int, high: int | None = None) -> Callable[[Any], bool]:
    return lambda v: isinstance(v, int) and not isinstance(v, bool) and low <= v and (high is None or v <= high)


def number(low: float, high: float, *, low_open: bool = False, high_open: bool = False) -> Callable[[Any], bool]:
    def ok(v):
        if not _number(v):
            return False
        return (v > low if low_open else v >= low) and (v < high if high_open else v <= high)

    return ok


def boolean(value: Any) -> bool:
    return isinstance(value, bool)


def one_of(*options: str) -> Callable[[Any], bool]:
    return lambda v: v in options


BIG = 1e30
REFERENCE_METHODS = ("greedy", "random", "fixed")  # heuristics quick enough to evaluate at every run's end
SEED = (integer(0, 2**63 - 1), "an integer in [0, 2^63 - 1]")
TRAINER = {
    "generations": (integer(1), "an integer >= 1"),
    "envs": (integer(1, 65536), "an integer in [1, 65536]"),
    "updates_per_generation": (integer(0), "an integer >= 0"),
    "batch_size": (integer(1), "an integer >= 1"),
    "replay_capacity": (integer(1), "an integer >= 1"),
    "learning_starts": (integer(0), "an integer >= 0"),
    "explore_fraction": (number(0, 1), "a number in [0, 1]"),
    "exploring_starts": (boolean, "true or false"),
    "eval_every": (integer(1), "an integer >= 1"),
    "eval_episodes": (integer(1, 65536), "an integer in [1, 65536]"),
    "eval_seed": SEED,
    "validation_seed": SEED,
    "checkpoint_every": (integer(1), "an integer >= 1"),
    "progress": (boolean, "true or false"),
    "references": (
        lambda v: isinstance(v, list) and all(name in REFERENCE_METHODS for name in v),
        f"a list of {', '.join(REFERENCE_METHODS)}",
    ),
}
LEARNER = {
    "population": (lambda v: v == 0 or integer(2, 4096)(v), "0 (no GA) or an integer in [2, 4096]"),
    "prioritized": (boolean, "true or false"),
    "multipass": (boolean, "true or false"),
    "actor_lr": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "critic_lr": (number(0, BIG, low_open=True), f"a number in (0, {BIG:g}]"),
    "hidden_sizes": (
        lambda v: isinstance(v, (list, tuple)) and len(v) > 0 and all(integer(1, 65536)(n) for n in v),
        "a non-empty list of integers in [1, 65536]",
    ),
    "gamma": (number(0, 1, high_open=True), "a number in [0, 1)"),
    "n_steps": (integer(1, 1024), "an integer in [1, 1024]"),
    "reward_scale": (number(0, BIG, low_open=True), f"a number in (0, {BIG:g}]"),
    "aoi_shaping": (boolean, "true or false"),
    "tau": (number(0, 1, low_open=True), "a number in (0, 1]"),
    "alpha": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "beta": (number(0, 1), "a number in [0, 1]"),
    "eps_init": (number(0, 1), "a number in [0, 1]"),
    "eps_end": (number(0, 1), "a number in [0, 1], at most eps_init"),
    "param_noise_std": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "explore_params": (one_of("actor", "uniform"), "one of actor, uniform"),
    "initial_delta": (lambda v: v is None or number(0, BIG)(v), "null or a number in [0, env.t_d]"),
    "population_init_std": (number(0, BIG, low_open=True), f"a number in (0, {BIG:g}]"),
    "mutation_rate": (number(0, 1), "a number in [0, 1]"),
    "mutation_scale": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "mutation_fraction": (number(0, 1), "a number in [0, 1]"),
    "grad_clip": (number(0, BIG, low_open=True), f"a number in (0, {BIG:g}]"),
    "inverting_gradients": (boolean, "true or false"),
    "actor_trains": (one_of("charge", "all"), "one of charge, all"),
    "actor_blocks": (one_of("all", "taken"), "one of all, taken"),
}
GREEDY = {
    "ris_waypoint": (boolean, "true or false"),
    "schedule": (one_of(*GREEDY_SCHEDULES), f"one of {', '.join(GREEDY_SCHEDULES)}"),
}
ROLLOUT = {
    "horizon": (integer(1, 10**6), "an integer in [1, 10^6]"),
    "samples": (integer(1, 65536), "an integer in [1, 65536]"),
    "score": (one_of(*ROLLOUT_SCORES), f"one of {', '.join(ROLLOUT_SCORES)}"),
}
TOP = {
    "seed": SEED,
    "threads": (lambda v: v is None or integer(1, 1024)(v), "null or an integer in [1, 1024]"),
}
PPO = {
    "action": (one_of("hybrid", "candidates"), "one of hybrid, candidates"),
    "greedy_prior": (number(-BIG, BIG), f"a number in [-{BIG:g}, {BIG:g}]"),
    "train_phase": (lambda v: v is None or v in PHASE_CONTROLLERS, f"null or one of {', '.join(PHASE_CONTROLLERS)}"),
    "network": (one_of("mlp", "attention"), "one of mlp, attention"),
    "hidden_sizes": LEARNER["hidden_sizes"],
    "embed_dim": (integer(1, 4096), "an integer in [1, 4096]"),
    "heads": (integer(1, 64), "an integer in [1, 64] that divides algo.embed_dim"),
    "attention_layers": (integer(1, 16), "an integer in [1, 16]"),
    "value_dim": (integer(1, 4096), "an integer in [1, 4096]"),
    "value_layers": (integer(1, 8), "an integer in [1, 8]"),
    "init_std": (number(0, BIG, low_open=True), f"a number in (0, {BIG:g}]"),
    "lr": (number(0, BIG), f"a number in [0, {BIG:g}] (0: the policy stays at its initialisation)"),
    "anneal_lr": (boolean, "true or false"),
    "epochs": (integer(1, 1000), "an integer in [1, 1000]"),
    "minibatch_size": (integer(1), "an integer >= 1"),
    "clip_epsilon": (number(0, 1, low_open=True), "a number in (0, 1]"),
    "entropy_coeff": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "param_entropy_coeff": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "critic_coeff": (number(0, BIG), f"a number in [0, {BIG:g}]"),
    "grad_clip": LEARNER["grad_clip"],
    "gamma": LEARNER["gamma"],
    "lmbda": (number(0, 1), "a number in [0, 1]"),
    "reward_scale": LEARNER["reward_scale"],
    "aoi_shaping": LEARNER["aoi_shaping"],
}
TEST = {  # an experiment's held-out test set (ris_torchrl.scenarios.test_set)
    "layouts": (integer(0, 10**4), "an integer in [0, 10^4]"),
    "first_layout": SEED,
    "scenarios": (
        lambda v: isinstance(v, list) and all(name in SCENARIO_NAMES for name in v),
        f"a list of {', '.join(SCENARIO_NAMES)}",
    ),
}
KINDS = ("pdqn", "pddpg", "dqn", "ppo", "heuristic")


def check_settings(cfg: DictConfig) -> None:
    """Raise ``ValueError`` for the first setting outside its allowed range (learner keys only
    for learning methods; the heuristics' configs do not have them)."""

    def check(key: str, rule: tuple[Callable[[Any], bool], str]) -> None:
        value = OmegaConf.select(cfg, key, default=None, throw_on_missing=False)
        value = OmegaConf.to_container(value) if OmegaConf.is_config(value) else value
        ok, allowed = rule
        if not ok(value):
            raise ValueError(f"{key}={value!r} is invalid: allowed {allowed}")

    for key, rule in TOP.items():
        check(key, rule)
    if cfg.get("test"):
        for key, rule in TEST.items():
            check(f"test.{key}", rule)
    check("algo.kind", (one_of(*KINDS), f"one of {', '.join(KINDS)}"))
    for key, rule in TRAINER.items():
        check(f"trainer.{key}", rule)
    if cfg.algo.kind == "heuristic":
        if cfg.algo.name == "greedy":
            for key, rule in GREEDY.items():
                check(f"algo.{key}", rule)
        if cfg.algo.name == "rollout":
            for key, rule in ROLLOUT.items():
                check(f"algo.{key}", rule)
        return
    if cfg.algo.kind == "ppo":
        for key, rule in PPO.items():
            check(f"algo.{key}", rule)
        if cfg.algo.embed_dim % cfg.algo.heads:
            raise ValueError(
                f"algo.heads={cfg.algo.heads!r} is invalid: allowed a divisor of algo.embed_dim={cfg.algo.embed_dim}"
            )
        return
    for key, rule in LEARNER.items():
        check(f"algo.{key}", rule)
    algo = cfg.algo
    if algo.population and algo.kind != "pdqn":
        raise ValueError(
            f"algo.population={algo.population!r} is invalid with algo.kind={algo.kind}: allowed 0 "
            "(the GA population needs a P-DQN critic to pick the devices)"
        )
    if algo.eps_end > algo.eps_init:
        raise ValueError(f"algo.eps_end={algo.eps_end!r} is invalid: allowed [0, algo.eps_init={algo.eps_init!r}]")
    t_d = OmegaConf.select(cfg, "env.t_d")
    if algo.initial_delta is not None and t_d is not None and algo.initial_delta > t_d:
        raise ValueError(f"algo.initial_delta={algo.initial_delta!r} is invalid: allowed null or [0, env.t_d={t_d}]")

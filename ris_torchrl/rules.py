"""The allowed ranges of settings, as ``(check, words)`` pairs: ``check(value)`` is True inside
the range, ``words`` says it in the one-line error. A config group's settings are a dataclass
whose fields declare their type and, with `setting`, their range (the trainer's in
`ris_torchrl.settings`, each method's beside its code, its class's ``settings``);
`ris_torchrl.settings.check_settings` checks them all before a run starts."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

from omegaconf import MISSING

Rule = tuple[Callable[[Any], bool], str]
BIG = 1e30


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def integer(low: int, high: int | None = None) -> Rule:
    """An integer in [low, high] (no upper bound when ``high`` is None)."""
    words = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
    return (
        lambda v: isinstance(v, int) and not isinstance(v, bool) and low <= v and (high is None or v <= high),
        words,
    )


def number(low: float, high: float = BIG, *, low_open: bool = False, high_open: bool = False) -> Rule:
    """A finite number between ``low`` and ``high``, each end closed unless ``*_open``."""

    def ok(v):
        if not _number(v):
            return False
        return (v > low if low_open else v >= low) and (v < high if high_open else v <= high)

    words = f"a number in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    return ok, words


def one_of(*options: str) -> Rule:
    return (lambda v: v in options), f"one of {', '.join(options)}"


def nullable(rule: Rule) -> Rule:
    """``rule``'s range or null."""
    check, words = rule
    return (lambda v: v is None or check(v)), f"null or {words}"


def sizes(low: int = 1, high: int = 65536) -> Rule:
    """A non-empty list of integers in [low, high] (hidden layer sizes)."""
    check, words = integer(low, high)
    return (
        lambda v: isinstance(v, (list, tuple)) and len(v) > 0 and all(check(n) for n in v),
        f"a non-empty list of integers in [{low}, {high}]",
    )


def names(*options: str) -> Rule:
    """A list whose every item is one of ``options``."""
    return (lambda v: isinstance(v, list) and all(name in options for name in v)), f"a list of {', '.join(options)}"


def with_words(rule: Rule, words: str) -> Rule:
    """``rule`` with its range said as ``words``."""
    return rule[0], words


def integer_range(low: int, high: int) -> Rule:
    """A list [a, b] of integers with low <= a <= b <= high."""
    check, _ = integer(low, high)
    return (
        lambda v: isinstance(v, (list, tuple)) and len(v) == 2 and all(check(n) for n in v) and v[0] <= v[1],
        f"a list [a, b] of integers with {low} <= a <= b <= {high}",
    )


BOOLEAN: Rule = ((lambda v: isinstance(v, bool)), "true or false")
SEED = with_words(integer(0, 2**63 - 1), "an integer in [0, 2^63 - 1]")
# shared by the learners
HIDDEN_SIZES = sizes()
GAMMA = number(0, 1, high_open=True)
GRAD_CLIP = number(0, low_open=True)
REWARD_SCALE = number(0, low_open=True)


def check(name: str, value: Any, rule: Rule) -> None:
    """``ValueError`` (one line: the name, the value, the allowed range) where ``value`` is outside ``rule``."""
    ok, words = rule
    if not ok(value):
        raise ValueError(f"{name}={value!r} is invalid: allowed {words}")


def setting(rule: Rule, default: Any = MISSING, absent: Any = MISSING) -> Any:
    """A dataclass field with its allowed range ``rule`` (the value itself comes from the YAML:
    ``MISSING`` by default); ``absent``: for a setting added later, the value that runs written
    before it existed behaved as (`absent_settings`)."""
    metadata = {"rule": rule} if absent is MISSING else {"rule": rule, "absent": absent}
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=lambda: default, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def absent_settings(settings: type) -> dict[str, Any]:
    """Field name -> the value a run written before the field existed behaved as."""
    return {f.name: f.metadata["absent"] for f in dataclasses.fields(settings) if "absent" in f.metadata}


def rules_of(settings: type) -> dict[str, Rule]:
    """Field name -> rule of a settings dataclass (its fields declared with `setting`)."""
    return {f.name: f.metadata["rule"] for f in dataclasses.fields(settings) if "rule" in f.metadata}

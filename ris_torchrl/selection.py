"""The choice of the policy a run returns: every ``trainer.eval_every`` generations (and at the
last) the current policy plays the validation episodes and the evaluation episodes; the one best
on validation is kept. Validation chooses, the evaluation episodes only report."""

from __future__ import annotations

from collections.abc import Callable

from .checkpoint import RunState
from .envs import SystemConfig
from .evaluation import evaluate
from .run_files import REPORTED


class Selection:
    """Evaluation and selection on ``system`` with the protocol of ``trainer`` (episodes, seeds)."""

    def __init__(self, system: SystemConfig, trainer, device):
        self.system, self.trainer, self.device = system, trainer, device

    def due(self, generation: int) -> bool:
        """Whether generation ``generation`` evaluates its policy (every ``trainer.eval_every``, and the last)."""
        return generation % self.trainer.eval_every == 0 or generation == self.trainer.generations

    def evaluate(self, make_policy: Callable, seed: int, progress: str | None = None):
        """`ris_torchrl.evaluation.evaluate`: ``trainer.eval_episodes`` episodes of env seed ``seed``."""
        return evaluate(make_policy, self.system, self.trainer.eval_episodes, seed, self.device, progress=progress)

    def select(self, row: dict, generation: int, make_policy: Callable, params: dict, state: RunState) -> None:
        """Evaluate the policy of ``params`` (``make_policy(params)``) on the validation and the
        evaluation episodes into ``row``; keep it in ``state`` as the returned policy if its
        validation return is the best so far."""
        policy = make_policy(params)
        validation, _, _ = self.evaluate(policy, self.trainer.validation_seed)
        summary, _, _ = self.evaluate(policy, self.trainer.eval_seed)
        row["val_return"] = validation["return"]
        row.update({f"eval_{k}": summary[k] for k in REPORTED})
        if validation["return"] > state.selected_return:
            state.selected_params, state.selected_return = params, validation["return"]
            state.selected_generation = generation

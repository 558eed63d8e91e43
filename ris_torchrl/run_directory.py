"""A run's directory while it trains: its ``config.yaml``, its atomic checkpoint (the run's
`ris_torchrl.checkpoint.RunState`, the method's state and the process RNGs; restored for
``resume=``), and its metrics (``metrics.csv`` and the TorchRL logger)."""

from __future__ import annotations

import contextlib
from pathlib import Path

from torchrl.checkpoint import GlobalRNGState
from torchrl.record.loggers import get_logger

from . import checkpoint
from .run_files import write_metrics
from .schemas import LoggerSettings
from .settings import RunSettings


class RunDirectory:
    """The files of one run under ``path``; ``config.yaml`` is written at once. ``state`` is the
    run's `ris_torchrl.checkpoint.RunState` (generations done, metrics rows, selected policy)."""

    def __init__(self, path: str | Path, settings: RunSettings):
        self.path, self.resume_from = Path(path), settings.resume
        self.path.mkdir(parents=True, exist_ok=True)
        checkpoint.write_text_atomic(self.path / checkpoint.CONFIG_NAME, settings.config_yaml)
        self.state = checkpoint.RunState()
        self.saved_generation = None  # the generation of the checkpoint on disk
        self.logging, self.name = settings.logger, settings.algo.name
        self.logger = None  # it starts with the first row

    @property
    def checkpoint_file(self) -> Path:
        return self.path / checkpoint.CHECKPOINT_NAME

    def resume(self) -> dict | None:
        """The checkpoint of ``resume=`` (the run's state and the process RNGs restored here), or None for a new run."""
        if not self.resume_from:
            return None
        saved = checkpoint.load(self.resume_from)
        self.state = checkpoint.RunState.from_checkpoint(saved)
        self.saved_generation = self.state.generation
        with self.restoring():
            GlobalRNGState().load_state_dict(saved["global_rng"])
        return saved

    @contextlib.contextmanager
    def restoring(self):
        """Around a method's ``load_state_dict``: a checkpoint of another config's networks or
        layout becomes one line naming the file."""
        try:
            yield
        except (KeyError, RuntimeError, TypeError, ValueError) as error:
            file = checkpoint.find_checkpoint(self.resume_from)
            reason = checkpoint.error_line(error)
            raise checkpoint.RunFileError(f"{file} does not fit this run's config ({reason})") from error

    def save(self, generation: int, method_state: dict, current: dict) -> None:
        """Write the checkpoint of ``generation`` atomically: the method's state entries, the run's
        state (``current`` parameters standing in for the returned policy until one is selected)."""
        self.state.save(self.checkpoint_file, generation, method_state, current)
        self.saved_generation = generation

    def resume_hint(self) -> str:
        """Where the checkpoint is and how to continue from it (one line)."""
        return f"checkpoint written to {self.checkpoint_file}; continue with resume={self.path}"

    def record(self, row: dict) -> None:
        """Append a generation's row to the history, the logger and metrics.csv."""
        self.state.history.append(row)
        self.logger = self.logger or make_logger(self.logging, self.name, self.path)
        self.logger.log_metrics(row, step=row["generation"])
        write_metrics(self.path, self.state.history)


def make_logger(settings: LoggerSettings, name: str, run_dir: Path):
    """A TorchRL logger of experiment ``name``: CSV (default), TensorBoard or W&B, writing under the run directory."""
    kwargs = {}
    if settings.backend == "wandb":  # TorchRL hands only wandb_kwargs to wandb.init
        kwargs["wandb_kwargs"] = {"project": settings.project, "mode": settings.mode or "offline"}
    return get_logger(settings.backend, logger_name=str(run_dir / "logs"), experiment_name=name, **kwargs)

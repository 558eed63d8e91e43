"""A run directory on disk: its atomic checkpoint (loads with ``torch.load(weights_only=True)``),
its config, and the lock that keeps one ``ris-train`` process per directory.

Kept beside ``torchrl.checkpoint``: a run's state is one file (``checkpoint.pt``) replaced
atomically, where ``Checkpoint`` writes a directory of per-component payloads; the process RNGs
come from TorchRL's ``GlobalRNGState``."""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict, TensorDictBase

CHECKPOINT_NAME = "checkpoint.pt"
CONFIG_NAME = "config.yaml"
LOCK_NAME = ".lock"
CHECKPOINT_KEYS = ("generation", "history", "agent", "best_actor", "best_critic", "selection")


def holds_run(path) -> bool:
    """Whether ``path`` (a string) is a run directory with its checkpoint (a setting naming a trained run)."""
    return isinstance(path, str) and (Path(path) / CHECKPOINT_NAME).is_file()


def returned_params(state: dict) -> dict[str, TensorDict]:
    """The parameters of the policy a loaded checkpoint ``state`` returns, ``{"actor": ..., "critic": ...}``."""
    return {name: TensorDict(state[f"best_{name}"], batch_size=[]) for name in ("actor", "critic")}


@dataclass
class RunState:
    """A run's own state, beside its method's: the generations done, the metrics rows, and the
    selected (returned) policy: its parameters, validation return and generation. One
    checkpoint holds it with the method's `state_dict` entries and the process RNGs."""

    generation: int = 0
    history: list[dict] = field(default_factory=list)
    selected_params: dict[str, TensorDict] | None = None
    selected_return: float = float("-inf")
    selected_generation: int = 0

    def returned(self, current: dict[str, TensorDict]) -> dict[str, TensorDict]:
        """The parameters the run returns: the best on validation so far, else ``current``."""
        return self.selected_params if self.selected_params is not None else current

    def save(self, file: str | Path, generation: int, method_state: dict, current: dict[str, TensorDict]) -> None:
        """Write the checkpoint of ``generation`` atomically: ``method_state``'s entries, this
        state (``current`` standing in for the returned policy until one is selected), the RNGs."""
        from torchrl.checkpoint import GlobalRNGState

        returned = self.returned(current)
        selection = {"val_return": self.selected_return, "generation": self.selected_generation}
        save_atomic(
            {
                **method_state,
                "generation": generation,
                "history": self.history,
                "best_actor": returned["actor"].to_dict(),
                "best_critic": returned["critic"].to_dict(),
                "selection": selection,
                "global_rng": GlobalRNGState().state_dict(),
            },
            file,
        )

    @classmethod
    def from_checkpoint(cls, state: dict) -> RunState:
        """The run's state in a loaded checkpoint (`load`)."""
        selection = state["selection"]
        params = returned_params(state)
        return cls(state["generation"], state["history"], params, selection["val_return"], selection["generation"])


class RunFileError(ValueError):
    """A file of a run directory is missing, unreadable or not what ``ris-train`` wrote; the
    message names the file (one line)."""


def error_line(error: BaseException) -> str:
    """One line for an exception: its type and the first line of its message."""
    lines = str(error).strip().splitlines()
    return f"{type(error).__name__}: {lines[0]}" if lines else type(error).__name__


def save_atomic(state: dict, file: str | Path) -> Path:
    """Write ``state`` to a temporary file next to ``file``, then rename it over ``file``: a crash
    leaves either the old or the new checkpoint, never a partial one."""
    file = Path(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=file.parent, prefix=f".{file.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            torch.save(state, stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, file)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return file


def write_text_atomic(file: str | Path, text: str) -> Path:
    """Write ``text`` to ``file`` through a temporary file and a rename (never a partial file)."""
    file = Path(file)
    temporary = file.with_name(f".{file.name}.tmp")
    temporary.write_text(text)
    temporary.replace(file)
    return file


def load_params(params: TensorDictBase, module: torch.nn.Module) -> None:
    """Copy the parameters ``params`` of a checkpoint into ``module``'s own tensors, in place (a
    loss or an optimiser that holds them trains the loaded values), after checking that they fit:
    each of them names a tensor of ``module`` of the same shape and each of ``module``'s
    parameters is among them, else `RunFileError` naming the first that differs (a checkpoint of
    another network size, device count or version of the code)."""

    def shapes(tensors: TensorDictBase) -> dict[str, tuple]:
        return {".".join(k) if isinstance(k, tuple) else k: tuple(v.shape) for k, v in tensors.items(True, True)}

    mine, theirs = shapes(TensorDict.from_module(module)), shapes(params)
    wrong = [key for key in theirs if mine.get(key) != theirs[key]]
    wrong += [name for name, _ in module.named_parameters() if name not in theirs]
    if wrong:
        key = wrong[0]
        raise RunFileError(
            f"the checkpoint's parameters do not fit this network: {key} has shape "
            f"{theirs.get(key, 'none')} in the checkpoint and {mine.get(key, 'none')} here"
        )
    with torch.no_grad():
        TensorDict.from_module(module).update_(params)


def find_checkpoint(path: str | Path) -> Path:
    """The checkpoint file itself, or ``checkpoint.pt`` inside a run directory."""
    path = Path(path)
    file = path / CHECKPOINT_NAME if path.is_dir() else path
    if not file.is_file():
        raise RunFileError(f"no checkpoint at {file} (pass a run directory or a checkpoint file)")
    return file


def load(path: str | Path) -> dict:
    """Load a checkpoint with the safe unpickler (tensors, containers and primitives only);
    `RunFileError` if it is truncated, foreign or lacks what ``ris-train`` writes."""
    file = find_checkpoint(path)
    try:
        state = torch.load(file, weights_only=True, map_location="cpu")
    except Exception as error:  # truncated, not a torch file, or unsafe objects
        raise RunFileError(f"{file} is not a readable checkpoint ({error_line(error)})") from error
    missing = [key for key in CHECKPOINT_KEYS if not isinstance(state, dict) or key not in state]
    if missing:
        raise RunFileError(f"{file} is not a ris-train checkpoint (missing: {', '.join(missing)})")
    return state


def load_config(run_dir: str | Path) -> DictConfig:
    """The ``config.yaml`` a run wrote; `RunFileError` if it is not a readable config mapping."""
    file = Path(run_dir) / CONFIG_NAME
    try:
        config = OmegaConf.load(file)
    except Exception as error:
        raise RunFileError(f"{file} is not a readable config ({error_line(error)})") from error
    if not isinstance(config, DictConfig) or not {"env", "algo", "trainer"} <= set(config):
        raise RunFileError(f"{file} is not a ris-train config (it needs the env, algo and trainer sections)")
    return config


@contextlib.contextmanager
def locked(run_dir: str | Path) -> Iterator[None]:
    """Hold the run directory's lock (``.lock``, released when the process ends, even by
    SIGKILL); `RunFileError` if another process holds it. Once held, the temporary files of a
    checkpoint write that a killed process left behind are removed."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    with (run_dir / LOCK_NAME).open("a+") as stream:
        try:
            fcntl.flock(stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            stream.seek(0)
            owner = stream.read().strip() or "?"
            raise RunFileError(
                f"{run_dir} is in use by another ris-train (pid {owner}): wait for it, or choose another hydra.run.dir"
            ) from None
        stream.truncate(0)
        stream.write(str(os.getpid()))
        stream.flush()
        for stale in run_dir.glob(f".{CHECKPOINT_NAME}.*.tmp"):
            stale.unlink(missing_ok=True)
        try:
            yield
        finally:
            fcntl.flock(stream, fcntl.LOCK_UN)

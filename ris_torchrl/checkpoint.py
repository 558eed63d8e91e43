"""Atomic checkpoints that load with ``torch.load(weights_only=True)``.

Kept beside ``torchrl.checkpoint``: a run's state is one file (``checkpoint.pt``) replaced
atomically, where ``Checkpoint`` writes a directory of per-component payloads; the process RNGs
come from TorchRL's ``GlobalRNGState``."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import torch

CHECKPOINT_NAME = "checkpoint.pt"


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


def find_checkpoint(path: str | Path) -> Path:
    """The checkpoint file itself, or ``checkpoint.pt`` inside a run directory."""
    path = Path(path)
    file = path / CHECKPOINT_NAME if path.is_dir() else path
    if not file.is_file():
        raise FileNotFoundError(f"no checkpoint at {file} (pass a run directory or a checkpoint file)")
    return file


def load(path: str | Path) -> dict:
    """Load a checkpoint with the safe unpickler (tensors, containers and primitives only)."""
    return torch.load(find_checkpoint(path), weights_only=True, map_location="cpu")

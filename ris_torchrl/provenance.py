"""Where a result comes from: the date, the git commit of the code that produced it and the machine
it ran on, written into every run's ``summary.json`` and every report (torch imported only to name
the machine's vector path: ``ris-report`` stays free of it)."""

from __future__ import annotations

import datetime
import platform
import subprocess
from pathlib import Path

from . import __version__
from .portable import pinned

SOURCE = Path(__file__).resolve().parent


def commit() -> str:
    """The source tree's commit (short hash, ``+dirty`` with uncommitted changes to the package's
    tracked files: code and configs; a change to the docs or to committed runs leaves a result
    as it was), or ``v<version>`` where the package is not a git checkout."""

    def git(*args: str) -> str:
        done = subprocess.run(["git", "-C", str(SOURCE), *args], capture_output=True, text=True, timeout=10, check=True)
        return done.stdout.strip()

    try:
        head = git("rev-parse", "--short", "HEAD")
        return head + ("+dirty" if git("status", "--porcelain", "--untracked-files=no", "--", ".") else "")
    except (OSError, subprocess.SubprocessError):
        return f"v{__version__}"


# the commit of the code this process imported: a run started before a later commit names its own code
LOADED_COMMIT = commit()


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name (Linux's ``/proc/cpuinfo``; the platform's processor string elsewhere)."""
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine() or "unknown CPU"


def machine() -> str:
    """The CPU model and the vector path torch's kernels dispatch to (``AVX512``, ``AVX2``, ...):
    the two that decide whether a CPU run regenerates bit for bit elsewhere; ``portable`` where
    the code paths are pinned (`ris_torchrl.portable`)."""
    import torch

    return f"{cpu_model()}, {torch.backends.cpu.get_cpu_capability()}" + (", portable" if pinned() else "")


def provenance() -> dict[str, str]:
    """``{"commit": ..., "date": ..., "machine": ...}``: the commit of the code this process
    imported (`LOADED_COMMIT`), today's date (UTC, ISO) and the `machine`."""
    today = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    return {"commit": LOADED_COMMIT, "date": today, "machine": machine()}

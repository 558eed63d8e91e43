"""Where a result comes from: the date and the git commit of the code that produced it, written
into every run's ``summary.json`` and every report (no torch import: ``ris-report`` uses it)."""

from __future__ import annotations

import datetime
import subprocess
from pathlib import Path

from . import __version__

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


def provenance() -> dict[str, str]:
    """``{"commit": ..., "date": ...}``: the code's commit and today's date (UTC, ISO)."""
    return {"commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")}

"""``portable=true``: a CPU run that regenerates bit for bit on any x86-64 machine with AVX2.

Two libraries choose their code path from the CPU, and their paths round differently: ATen's
vectorised kernels (``ATEN_CPU_CAPABILITY``: no vectors, AVX2, AVX-512) and MKL's BLAS, which
torch's linear layers call (``MKL_CBWR``: MKL's conditional numerical reproducibility;
``COMPATIBLE`` takes one code path on every x86-64 CPU). Measured on an AMD EPYC with AVX-512
(2026-12-24, ``algo=ipdqn seed=0``, 3 generations, 42 metric values): ATen without vectors
changes 23 of them and MKL's compatible path 22 against the defaults; AVX2 against AVX-512, and
MKL's instruction cap ``MKL_ENABLE_INSTRUCTIONS``, change none there. The portable setting pins
both libraries (and oneDNN's instruction set, ``ONEDNN_MAX_CPU_ISA``) before torch loads, so it
is read from ``ris-train``'s command line: ``portable=true`` (or ``resume=`` of a run that had it).
Not promised: another BLAS than MKL (an ARM machine, a torch built without MKL), another torch
or another GPU; a portable run's numbers differ from a default run's on the same machine.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

PINNED = {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "COMPATIBLE", "ONEDNN_MAX_CPU_ISA": "AVX2"}
TRUE = ("true", "yes", "1", "on")


def asked(overrides: list[str]) -> bool:
    """Whether ``ris-train``'s overrides ask for the portable setting: ``portable=true``, or
    ``resume=<run dir or checkpoint>`` of a run whose ``config.yaml`` has it."""
    values = dict(arg.split("=", 1) for arg in overrides if "=" in arg and not arg.startswith("-"))
    if "portable" in values:
        return values["portable"].strip().lower() in TRUE
    resume = values.get("resume")
    if not resume or resume == "null":
        return False
    run_dir = Path(resume) if Path(resume).is_dir() else Path(resume).parent
    config = run_dir / "config.yaml"
    return config.is_file() and bool((yaml.safe_load(config.read_text()) or {}).get("portable", False))


def pin(environ: dict = os.environ) -> None:
    """Pin the code paths (`PINNED`) in ``environ``; in this process's own environment it must
    run before torch is imported, and the processes it starts (a sweep's workers) inherit it."""
    environ.update(PINNED)


def pinned(environ: dict = os.environ) -> bool:
    """Whether every code path of `PINNED` is pinned in ``environ``."""
    return all(environ.get(key) == value for key, value in PINNED.items())


def check(portable: bool) -> None:
    """For a run with ``portable=true``: a clear error where the paths were not pinned before
    torch loaded, or where the CPU cannot take the pinned AVX2 path."""
    if not portable:
        return
    if not pinned():
        raise ValueError(
            "portable=true pins MKL and ATen before torch loads: give it on ris-train's command line "
            "(not in a YAML file), or call ris_torchrl.portable.pin() before importing torch"
        )
    import torch

    capability = torch.backends.cpu.get_cpu_capability()
    if capability != "AVX2":
        raise ValueError(f"portable=true needs a CPU with AVX2: this one runs ATen's {capability} kernels")

"""Bit-for-bit regeneration: a run repeats in another process, and with ``portable=true`` under
another vector path (`ris_torchrl.portable`); every checkpoint tensor compared bitwise."""

from __future__ import annotations

import os
import runpy
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml

from ris_torchrl import portable

RIS_TRAIN = Path(sys.executable).parent / "ris-train"
RUN = ["algo=ipdqn", "seed=0", "trainer=smoke", "trainer.generations=2", "trainer.progress=false"]


def train(run_dir, *overrides: str, env: dict | None = None, sweep: bool = False):
    """``ris-train`` in its own process (a one-run ``-m`` sweep with ``sweep``); the checkpoint."""
    where = [f"hydra.sweep.dir={run_dir}", "hydra.sweep.subdir=run"] if sweep else [f"hydra.run.dir={run_dir}"]
    command = [str(RIS_TRAIN), *(["-m", "+launcher=serial"] if sweep else []), *RUN, *overrides, *where]
    done = subprocess.run(command, capture_output=True, text=True, env={**os.environ, **(env or {})}, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return torch.load((run_dir / "run" if sweep else run_dir) / "checkpoint.pt", weights_only=False)


def leaves(state, path: str = ""):
    """(path, value) of every leaf of a checkpoint, wall times (``*_s``) left out."""
    if isinstance(state, dict):
        for key, value in state.items():
            yield from leaves(value, f"{path}/{key}")
    elif isinstance(state, (list, tuple)):
        for index, value in enumerate(state):
            yield from leaves(value, f"{path}/{index}")
    elif not path.endswith("_s"):
        yield path, state


def differences(first, second) -> list[str]:
    """The leaves where two checkpoints differ: tensors by their bytes, other values by equality."""
    a, b = dict(leaves(first)), dict(leaves(second))
    assert a.keys() == b.keys()

    def same(x, y) -> bool:
        if isinstance(x, torch.Tensor):
            return x.dtype == y.dtype and x.shape == y.shape and x.numpy().tobytes() == y.numpy().tobytes()
        return x == y or (x != x and y != y)  # NaN equals NaN here

    return [path for path in a if not same(a[path], b[path])]


def test_the_portable_setting_is_read_from_the_command_line_and_from_a_resumed_run(tmp_path):
    assert portable.asked(["algo=ipdqn", "portable=true"]) and not portable.asked(["portable=false"])
    assert not portable.asked(["algo=ipdqn", "resume=null"])
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({"portable": True}))
    assert portable.asked([f"resume={tmp_path}"]) and portable.asked([f"resume={tmp_path / 'checkpoint.pt'}"])
    environ = {"MKL_CBWR": "AUTO"}
    portable.pin(environ)
    assert portable.pinned(environ) and environ["MKL_CBWR"] == "COMPATIBLE"


def test_a_portable_run_whose_paths_were_not_pinned_is_refused(monkeypatch):
    for key in portable.PINNED:
        monkeypatch.delenv(key, raising=False)
    portable.check(False)
    with pytest.raises(ValueError, match="portable=true pins MKL and ATen before torch loads"):
        portable.check(True)


@pytest.mark.e2e  # six smoke runs in their own processes, about 10 s each
def test_a_run_regenerates_bit_for_bit_and_with_portable_under_another_vector_path(tmp_path):
    """The same run in two processes that differ in directory, hash seed and launcher gives the
    same checkpoint, bit for bit. ATen forced to no vectors against its widest path changes the
    run; with ``portable=true`` it does not (the setting pins the path)."""
    plain = train(tmp_path / "plain")
    other = train(tmp_path / "other", env={"PYTHONHASHSEED": "7"}, sweep=True)
    assert not differences(plain, other)

    widest, none = {"ATEN_CPU_CAPABILITY": "avx512"}, {"ATEN_CPU_CAPABILITY": "default"}
    if not differences(train(tmp_path / "widest", env=widest), train(tmp_path / "none", env=none)):
        pytest.skip("ATen's vector paths give equal numbers on this CPU: nothing for the setting to pin")
    first = train(tmp_path / "portable_widest", "portable=true", env=widest)
    second = train(tmp_path / "portable_none", "portable=true", env=none)
    assert not differences(first, second)


def test_first_difference_names_the_first_operation_whose_result_differs(tmp_path, capsys):
    """tools/first_difference.py: two records of the same computation agree; where one input is
    nudged in its last bit, the first differing line is the operation that reads it."""
    tool = runpy.run_path(str(Path(__file__).parents[1] / "tools" / "first_difference.py"))

    def run(out, nudge: float) -> None:
        with out.open("w") as stream, tool["OperationRecorder"](stream):
            x = torch.linspace(0, 1, 8, dtype=torch.float64) * 2
            (x + nudge).exp().sum()

    run(tmp_path / "a.ops", 0.0)
    run(tmp_path / "b.ops", 0.0)
    run(tmp_path / "c.ops", 1e-15)
    assert tool["compare"](tmp_path / "a.ops", tmp_path / "b.ops") is None
    index = tool["compare"](tmp_path / "a.ops", tmp_path / "c.ops")
    assert "aten.add" in (tmp_path / "a.ops").read_text().splitlines()[index]

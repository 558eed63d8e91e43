"""The first torch operation whose result differs between two runs of ``ris-train``.

Record a short run once per condition (each in its own process: the code paths are read when
torch loads), then compare the records::

    python tools/first_difference.py record /tmp/a.ops algo=ipdqn trainer=smoke
    MKL_CBWR=COMPATIBLE python tools/first_difference.py record /tmp/b.ops algo=ipdqn trainer=smoke
    python tools/first_difference.py compare /tmp/a.ops /tmp/b.ops

A record has one line per operation that torch dispatched: its index, name, output shapes and a
hash of the output bytes. Every operation before the first differing line returned the same
bytes, so that operation's inputs were equal and the operation itself rounds differently.
``record --stack-at N`` also prints the Python stack of operation N (where the project called it).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import tempfile
import traceback
from pathlib import Path

import torch
from torch.utils._python_dispatch import TorchDispatchMode

UNINITIALISED = ("aten.empty", "aten.new_empty", "aten.set_")  # memory not yet written: its bytes mean nothing


def digest(tensors: list[torch.Tensor]) -> str:
    """A short hash of the tensors' bytes (numpy's dtypes; others in float64)."""
    blake = hashlib.blake2b(digest_size=8)
    for tensor in tensors:
        tensor = tensor.detach().cpu()
        try:
            blake.update(tensor.numpy().tobytes())
        except TypeError:  # a dtype numpy lacks (bfloat16)
            blake.update(tensor.double().numpy().tobytes())
    return blake.hexdigest()


class OperationRecorder(TorchDispatchMode):
    """Writes index, name, output shapes and output hash of every dispatched operation."""

    def __init__(self, stream, stack_at: int | None = None):
        super().__init__()
        self.stream, self.stack_at, self.index = stream, stack_at, 0

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        out = func(*args, **(kwargs or {}))
        outputs = out if isinstance(out, (tuple, list)) else [out]
        tensors = [item for item in outputs if isinstance(item, torch.Tensor) and item.layout == torch.strided]
        shapes = ";".join("x".join(map(str, tensor.shape)) for tensor in tensors)
        written = "-" if str(func).startswith(UNINITIALISED) else digest(tensors)
        self.stream.write(f"{self.index} {func} {shapes} {written}\n")
        if self.index == self.stack_at:
            project = [frame for frame in traceback.extract_stack() if "ris_torchrl" in frame.filename]
            print(f"operation {self.index} ({func}) called from:\n" + "".join(traceback.format_list(project)))
        self.index += 1
        return out


def record(out: Path, overrides: list[str], stack_at: int | None) -> None:
    """Run ``ris-train overrides`` in this process (one thread) under the recorder."""
    from ris_torchrl import portable
    from ris_torchrl.cli import ris_train

    if portable.asked(overrides):  # torch has loaded: pinning now would leave MKL on its own path
        raise SystemExit(f"set the variables on the command line instead of portable=true: {portable.PINNED}")
    run_dir = tempfile.mkdtemp(prefix="first-difference-")
    sys.argv = ["ris-train", *overrides, "threads=1", "trainer.progress=false", f"hydra.run.dir={run_dir}"]
    with out.open("w") as stream, OperationRecorder(stream, stack_at):
        try:
            ris_train()
        except SystemExit as stop:
            if stop.code:
                raise


def compare(first: Path, second: Path, context: int = 3) -> int | None:
    """Print the first operation whose output differs (with the ``context`` before it); its index."""
    a, b = first.read_text().splitlines(), second.read_text().splitlines()
    for index, (left, right) in enumerate(zip(a, b)):
        if left != right:
            for line in a[max(0, index - context) : index]:
                print(f"  same:  {line}")
            print(f"  first: {left}\n  vs     {right}")
            return index
    print(f"no difference in {min(len(a), len(b))} operations" + (" (lengths differ)" if len(a) != len(b) else ""))
    return None


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    verbs = parser.add_subparsers(dest="verb", required=True)
    recording = verbs.add_parser("record", help="run ris-train with the given overrides, recording every operation")
    recording.add_argument("out", type=Path)
    recording.add_argument("overrides", nargs="*")
    recording.add_argument("--stack-at", type=int, default=None, help="print the Python stack of this operation")
    comparing = verbs.add_parser("compare", help="the first operation whose output differs")
    comparing.add_argument("first", type=Path)
    comparing.add_argument("second", type=Path)
    args = parser.parse_args()
    if args.verb == "record":
        record(args.out, args.overrides, args.stack_at)
    else:
        compare(args.first, args.second)

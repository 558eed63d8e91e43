"""Milliseconds per AO-RIS call (Algorithm 3, ``env.phase=ao``) at the default rollout's batch
(11 receivers) and at 1024, against the plain element-by-element ascent, in one run.

    python benchmarks/ao_ris.py [--batches 11 1024] [--seconds 3] [--threads 1]

M = 64 elements, b = 2 bits, 5 sweeps at most, channels c_m ~ CN(0, 1) and h0 ~ CN(0, 0.25).
Columns: the plain ascent on torch tensors (every receiver, every element, every sweep, until no
receiver changes: the straightforward implementation) and `ao_phases` as shipped
(receivers at a fixed point leave; the sweeps on NumPy views on the CPU). Both give the same
levels (checked here).
"""

from __future__ import annotations

import argparse
import math
import time

import torch

from ris_torchrl.envs.channels import complex_normal, phase_shifts
from ris_torchrl.envs.phases import ao_phases


def plain_ascent(h_direct, cascade, bits, iters=5, generator=None):
    """Algorithm 3 over the whole batch, one element after another, as a plain loop."""
    n_levels = 2**bits
    step = 2.0 * math.pi / n_levels
    unit = phase_shifts(torch.arange(n_levels), bits)
    levels = list(torch.randint(n_levels, cascade.shape, generator=generator).unbind(-1))
    coefficients, angles = list(cascade.unbind(-1)), list(torch.angle(cascade).unbind(-1))
    chosen = [c * unit[level] for c, level in zip(coefficients, levels)]
    total = h_direct + torch.stack(chosen, -1).sum(-1)
    for _ in range(iters):
        changed = torch.zeros((), dtype=torch.bool)
        for m, (c, angle) in enumerate(zip(coefficients, angles)):
            rest = total - chosen[m]
            best = torch.round((torch.angle(rest) - angle) / step).long() % n_levels
            changed |= (best != levels[m]).any()
            levels[m], chosen[m] = best, c * unit[best]
            total = rest + chosen[m]
        if not changed:
            break
    return torch.stack(levels, -1)


def milliseconds(function, h_direct, cascade, seconds: float) -> float:
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        function(h_direct, cascade, 2, 5, torch.Generator().manual_seed(calls))
        calls += 1
    return 1e3 * (time.perf_counter() - start) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, nargs="+", default=[11, 1024])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), M = 64, b = 2, at most 5 sweeps\n")
    print("| batch | plain ascent (ms) | as shipped (ms) | speed-up |")
    print("| --- | --- | --- | --- |")
    schedules = (plain_ascent, ao_phases)
    for batch in args.batches:
        generator = torch.Generator().manual_seed(batch)
        h_direct = 0.5 * complex_normal((batch,), generator, "cpu")
        cascade = complex_normal((batch, 64), generator, "cpu")
        same = [f(h_direct, cascade, 2, 5, torch.Generator().manual_seed(0)) for f in schedules]
        if not all(torch.equal(same[0], levels) for levels in same):
            raise RuntimeError("the schedules disagree: the benchmark compares different algorithms")
        plain, shipped = (milliseconds(f, h_direct, cascade, args.seconds) for f in schedules)
        print(f"| {batch:,} | {plain:.2f} | {shipped:.2f} | {plain / shipped:.2f} |")


if __name__ == "__main__":
    main()

"""Env steps per second on the GPU against the CPU, the way a collector steps (random actions,
``step_and_maybe_reset`` on evolving states, phase ``optimal`` and ``ao``).

    python benchmarks/gpu.py [--batches 4096 65536] [--seconds 4]

Prints the card's name and one row per phase and batch; without CUDA it says so and stops. The
default run's generation on the GPU: ``python benchmarks/train_throughput.py --device cuda``.
"""

from __future__ import annotations

import argparse

import torch
from threads import collector_steps_per_second  # benchmarks/ is on the path when run as a script


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, nargs="+", default=[4096, 65536])
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()
    if not torch.cuda.is_available():
        print("CUDA is not available on this machine: nothing to measure")
        return
    print(f"{torch.cuda.get_device_name()}, torch {torch.__version__}, CPU side {torch.get_num_threads()} threads\n")
    print("| phase | batch | GPU steps/s | CPU steps/s | GPU / CPU |")
    print("| --- | --- | --- | --- | --- |")
    for phase in ("optimal", "ao"):
        for batch in args.batches:
            gpu = collector_steps_per_second(phase, batch, args.seconds, "cuda")
            cpu = collector_steps_per_second(phase, batch, args.seconds)
            print(f"| {phase} | {batch:,} | {gpu:,.0f} | {cpu:,.0f} | {gpu / cpu:.1f} |")


if __name__ == "__main__":
    main()

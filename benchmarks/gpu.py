"""Env steps per second on the GPU against the CPU, the way a collector steps (random actions,
``step_and_maybe_reset`` on evolving states, phase ``optimal`` and ``ao``).

    python benchmarks/gpu.py [--batches 4096 65536] [--seconds 4]

Prints the card's name and one row per phase and batch; without CUDA it says so and stops. The
default run's generation on the GPU: ``python benchmarks/train_throughput.py --device cuda``.
"""

from __future__ import annotations

import argparse
import time

import torch

from ris_torchrl import RISUAVEnv, SystemConfig


def steps_per_second(phase: str, batch: int, device: str, seconds: float) -> float:
    env = RISUAVEnv(SystemConfig(phase=phase), batch_size=(batch,), seed=0, device=device)
    td = env.reset()
    for _ in range(5):  # warm-up
        _, td = env.step_and_maybe_reset(env.rand_action(td))
    if device == "cuda":
        torch.cuda.synchronize()
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, td = env.step_and_maybe_reset(env.rand_action(td))
        steps += batch
    if device == "cuda":
        torch.cuda.synchronize()
    return steps / (time.perf_counter() - start)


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
            gpu = steps_per_second(phase, batch, "cuda", args.seconds)
            cpu = steps_per_second(phase, batch, "cpu", args.seconds)
            print(f"| {phase} | {batch:,} | {gpu:,.0f} | {cpu:,.0f} | {gpu / cpu:.1f} |")


if __name__ == "__main__":
    main()

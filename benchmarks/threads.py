"""Env steps per second with one and two torch threads, on an idle machine and beside one busy
single-threaded process: what ``threads`` (conf/config.yaml) should default to.

    python benchmarks/threads.py [--batch 1024] [--seconds 4]

Each measurement runs in a fresh process (the thread count is fixed at the first parallel op),
steps the env the way a collector does (random actions, ``step_and_maybe_reset`` on evolving
states, phase ``optimal``) and reports the steps per second. The competitor is another Python
process multiplying matrices with one torch thread, like a second run of a sweep.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time


def competitor(stop) -> None:
    import torch

    torch.set_num_threads(1)
    a = torch.randn(256, 256)
    while not stop.is_set():
        a = (a @ a).tanh()


def collector_steps_per_second(phase: str, batch: int, seconds: float, device: str = "cpu") -> float:
    """Env steps per second the way a collector steps: a fresh random action on the evolving
    state, then ``step_and_maybe_reset``, for ``seconds`` after 5 warm-up steps (GPU work
    finished before the clock reads)."""
    import torch

    from ris_torchrl import RISUAVEnv, SystemConfig

    def now() -> float:
        if device == "cuda":
            torch.cuda.synchronize()
        return time.perf_counter()

    env = RISUAVEnv(SystemConfig(phase=phase), batch_size=(batch,), seed=0, device=device)
    td = env.reset()
    for _ in range(5):  # warm-up
        _, td = env.step_and_maybe_reset(env.rand_action(td))
    steps, start = 0, now()
    while time.perf_counter() - start < seconds:
        _, td = env.step_and_maybe_reset(env.rand_action(td))
        steps += batch
    return steps / (now() - start)


def steps_per_second(threads: int, batch: int, seconds: float, queue) -> None:
    import torch

    torch.set_num_threads(threads)
    queue.put(collector_steps_per_second("optimal", batch, seconds))


def measure(threads: int, batch: int, seconds: float, busy: bool) -> float:
    context = mp.get_context("spawn")
    stop, queue = context.Event(), context.Queue()
    rival = context.Process(target=competitor, args=(stop,)) if busy else None
    if rival:
        rival.start()
        time.sleep(1.0)
    worker = context.Process(target=steps_per_second, args=(threads, batch, seconds, queue))
    worker.start()
    result = queue.get()
    worker.join()
    if rival:
        stop.set()
        rival.join()
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=1024)
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()
    print(f"{os.cpu_count()} CPUs, batch {args.batch}, phase optimal, {args.seconds:g} s per measurement\n")
    print("| machine | 1 thread (steps/s) | 2 threads (steps/s) | 2 threads / 1 thread |")
    print("| --- | --- | --- | --- |")
    for busy in (False, True):
        one, two = (measure(threads, args.batch, args.seconds, busy) for threads in (1, 2))
        state = "one other busy process" if busy else "idle"
        print(f"| {state} | {one:,.0f} | {two:,.0f} | {two / one:.2f} |")


if __name__ == "__main__":
    main()

"""Env steps per second of the batched RISUAVEnv against a plain per-environment NumPy loop.

    python benchmarks/env_throughput.py [--repeats 20] [--threads 1]

For each phase controller (``optimal``, ``ao``) and batch size (1, 16, 256, 1024, 4096) it times
the env the way a collector steps it (a fresh random action on the evolving state, then
``step_and_maybe_reset``), and the same slot written as a loop over environments in NumPy
(same channels, same controller, one environment at a time). Figures go to benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import torch

from ris_torchrl import RISUAVEnv, SystemConfig

BATCHES = (1, 16, 256, 1024, 4096)


# --- the plain baseline: one environment at a time, NumPy ---------------------------------------
def _steering(u, cfg):
    r, c = np.arange(cfg.m_r), np.arange(cfg.m_c)
    phase = r[:, None] * u[0] + c[None, :] * u[1]
    return np.exp(-2j * np.pi * cfg.spacing * phase).ravel()


def _optimal(h0, c, bits):
    n_levels = 2**bits
    step = 2 * np.pi / n_levels
    theta = np.angle(c)
    start = np.round(-theta / step).astype(int) % n_levels
    unit = np.exp(1j * step * np.arange(n_levels))
    total = h0 + np.sum(c * unit[start])
    best_value, best_levels = abs(total), start.copy()
    levels = start.copy()
    events = sorted(
        (np.remainder(theta[m] + (level + 0.5) * step, 2 * np.pi), m)
        for m in range(len(c))
        for level in range(n_levels)
    )
    for _, m in events:
        old = levels[m]
        levels[m] = (old + 1) % n_levels
        total += c[m] * (unit[levels[m]] - unit[old])
        if abs(total) > best_value:
            best_value, best_levels = abs(total), levels.copy()
    return best_levels


def _ao(h0, c, bits, iters, rng):
    n_levels = 2**bits
    unit = np.exp(2j * np.pi * np.arange(n_levels) / n_levels)
    levels = rng.integers(n_levels, size=len(c))
    total = h0 + np.sum(c * unit[levels])
    for _ in range(iters):
        changed = False
        for m in range(len(c)):
            rest = total - c[m] * unit[levels[m]]
            best = int(np.argmax(np.abs(rest + c[m] * unit)))
            changed |= best != levels[m]
            levels[m] = best
            total = rest + c[m] * unit[best]
        if not changed:
            break
    return levels


def numpy_step(state, action, cfg, rng):
    """One slot of one environment (the slot of docs/system-model.md, corrected accounting, linear harvest)."""
    pos, aoi, energy, devices = state
    n = int(action[0])
    a_x, a_y, delta = action[1][3 * n : 3 * n + 3]
    a_x, a_y = np.clip([a_x, a_y], -cfg.a_max, cfg.a_max)
    delta = float(np.clip(delta, 0, cfg.t_d))
    target = pos + np.array([a_x, a_y])
    new = np.clip(target, 0, [cfg.x_max, cfg.y_max])
    v = np.linalg.norm(new - pos) / cfg.t_d
    ratio = (v / cfg.v_h) ** 2
    power = (
        cfg.p_s * (1 + 3 * v**2 / cfg.u_r**2)
        + cfg.p_m * math.sqrt(math.sqrt(1 + ratio**2 / 4) - ratio / 2)
        + 0.5 * cfg.d0 * cfg.rho * cfg.z * cfg.g * v**3
    )
    uav = np.array([*new, cfg.h_u])
    ris = np.array(cfg.ris_positions[0])
    dev3 = np.c_[devices, np.zeros(len(devices))]
    d_ud = np.maximum(np.linalg.norm(dev3 - uav, axis=1), 1.0)
    g_ud = (rng.standard_normal(len(devices)) + 1j * rng.standard_normal(len(devices))) / math.sqrt(2)
    r = cfg.r_ud
    h_ud = np.sqrt(cfg.alpha_0 * d_ud**-cfg.k1) * (
        math.sqrt(r / (r + 1)) * np.exp(-2j * np.pi * d_ud / cfg.wavelength) + math.sqrt(1 / (r + 1)) * g_ud
    )
    d_ur = max(np.linalg.norm(uav - ris), 1.0)
    h_ur = math.sqrt(cfg.alpha_0 * d_ur**-cfg.k2) * _steering((uav - ris)[:2] / d_ur, cfg)
    d_rd = np.maximum(np.linalg.norm(dev3 - ris, axis=1), 1.0)
    m = cfg.m_r * cfg.m_c
    los = np.stack([_steering((dev3[k] - ris)[:2] / d_rd[k], cfg) for k in range(len(devices))])
    amplitude = np.sqrt(cfg.alpha_0 * d_rd**-cfg.k3)
    los = (amplitude * math.sqrt(cfg.r_rd / (cfg.r_rd + 1)))[:, None] * los
    scale = amplitude * math.sqrt(1 / (cfg.r_rd + 1))
    g_n = (rng.standard_normal(m) + 1j * rng.standard_normal(m)) / math.sqrt(2)
    cascade_n = (los[n] + scale[n] * g_n) * h_ur
    if cfg.phase == "optimal":
        levels = _optimal(h_ud[n], cascade_n, cfg.bits)
    else:
        levels = _ao(h_ud[n], cascade_n, cfg.bits, cfg.ao_iters, rng)
    weights = h_ur * np.exp(2j * np.pi * levels / 2**cfg.bits)
    z = (rng.standard_normal(len(devices)) + 1j * rng.standard_normal(len(devices))) / math.sqrt(2)
    reflected = los @ weights + scale * np.linalg.norm(weights) * z
    reflected[n] = cascade_n @ np.exp(2j * np.pi * levels / 2**cfg.bits)
    gain = np.abs(h_ud + reflected) ** 2
    available = np.minimum(cfg.e_max, energy + delta * cfg.eta * cfg.p_u * gain)
    need = (cfg.t_d - delta) * cfg.p_d
    transmits = available[n] >= need
    bits = (cfg.t_d - delta) * cfg.bandwidth * math.log2(1 + cfg.p_d * gain[n] / cfg.sigma2)
    aoi = aoi + 1
    if transmits and bits >= cfg.z_min and delta < cfg.t_d:
        aoi[n] = 1
    if transmits:
        available[n] -= need
    reward = -aoi.mean() - (power * cfg.t_d + cfg.p_u * delta) / cfg.omega
    return (new, aoi, available, devices), reward


def numpy_steps_per_second(cfg, env, envs, slots, rng):
    states = [
        (np.zeros(2), np.ones(cfg.n_devices), np.full(cfg.n_devices, cfg.e_max), env.device_positions.numpy())
        for _ in range(envs)
    ]
    low = np.tile([-cfg.a_max, -cfg.a_max, 0.0], cfg.n_devices)
    high = np.tile([cfg.a_max, cfg.a_max, cfg.t_d], cfg.n_devices)
    start = time.perf_counter()
    for _ in range(slots):
        for k in range(envs):
            action = (rng.integers(cfg.n_devices), rng.uniform(low, high))
            states[k], _ = numpy_step(states[k], action, cfg, rng)
    return envs * slots / (time.perf_counter() - start)


# --- the batched env ---------------------------------------------------------------------------
def torch_steps_per_second(cfg, batch, repeats):
    env = RISUAVEnv(cfg, batch_size=(batch,), seed=0)
    state = env.reset()
    _, state = env.step_and_maybe_reset(env.rand_action(state))  # warm-up
    start = time.perf_counter()
    for _ in range(repeats):
        _, state = env.step_and_maybe_reset(env.rand_action(state))
    return batch * repeats / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads\n")
    print("| controller | batch | RISUAVEnv steps/s | NumPy loop steps/s | ratio |")
    print("| --- | --- | --- | --- | --- |")
    rng = np.random.default_rng(0)
    for phase in ("optimal", "ao"):
        cfg = SystemConfig(phase=phase)
        env = RISUAVEnv(cfg)
        baseline = numpy_steps_per_second(cfg, env, envs=16, slots=8, rng=rng)
        for batch in BATCHES:
            fast = torch_steps_per_second(cfg, batch, args.repeats)
            print(f"| {phase} | {batch} | {fast:,.0f} | {baseline:,.0f} | {fast / baseline:,.1f} |")


if __name__ == "__main__":
    main()

"""Calibration measurements of the open defaults (docs/system-model.md, "Calibration"), printed as Markdown tables.

Every row is the mean (and the standard error) over ``--episodes`` episodes of the default layout,
run as one batch; each table varies one parameter around the defaults of ``SystemConfig``.

    python benchmarks/calibration.py --episodes 64 > calibration.md
"""

from __future__ import annotations

import argparse
import math

import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs import channels
from ris_torchrl.envs.energy import harvested_power
from ris_torchrl.envs.phases import configure
from ris_torchrl.policies import FixedPolicy, GreedyPolicy, RandomPolicy

POLICIES = {"greedy": GreedyPolicy, "random": RandomPolicy, "fixed": FixedPolicy}
PHASE_OF = {"greedy": "ao", "random": "random", "fixed": "fixed"}


def evaluate(policy: str, episodes: int, seed: int = 0, **changes) -> dict[str, tuple[float, float]]:
    """Average AoI, UAV energy per slot (J) and uploads per episode of a heuristic policy."""
    config = SystemConfig(**{"phase": PHASE_OF[policy], **changes})
    env = RISUAVEnv(config, batch_size=(episodes,), seed=seed)
    actor = POLICIES[policy](env)
    with torch.no_grad():
        rollout = env.rollout(config.n_slots, actor)["next"]
    per_episode = {
        "aoi": rollout["aoi_mean"].mean(-1),
        "energy": rollout["uav_energy"].mean(-1),
        "uploads": rollout["uploaded"].float().sum(-1),
        "return": rollout["reward"].squeeze(-1).sum(-1),
    }
    return {k: (v.mean().item(), v.std().item() / math.sqrt(episodes)) for k, v in per_episode.items()}


def row(label: str, stats: dict[str, tuple[float, float]]) -> str:
    cells = " | ".join(f"{m:.4g} ± {s:.2g}" for m, s in stats.values())
    return f"| {label} | {cells} |"


def table(title: str, rows: list[tuple[str, dict]]) -> str:
    head = f"\n**{title}**\n\n| setting | average AoI | UAV energy per slot (J) | uploads per episode | return |\n"
    return head + "| --- | --- | --- | --- | --- |\n" + "\n".join(row(label, stats) for label, stats in rows)


def link_budget() -> str:
    """Mean rate and harvested energy per slot vs horizontal distance, direct vs RIS-assisted."""
    cfg = SystemConfig(phase="optimal")
    samples = 4000
    lines = [
        "\n**Link budget** (UAV above the RIS or at distance d from the device; delta = 0.5 s; "
        f"mean over {samples} fading draws; RIS link with the `optimal` phases)\n",
        "| horizontal distance d (m) | direct rate (Mbit/s) | direct E_H per 0.5 s (J) "
        "| RIS-only rate, UAV above RIS, device at d from RIS (Mbit/s) | RIS E_H (J) |",
        "| --- | --- | --- | --- | --- |",
    ]
    ris = torch.tensor(cfg.ris_positions[0])
    for d in (0.0, 10.0, 20.0, 50.0, 100.0, 200.0):
        uav = torch.tensor([0.0, 0.0, cfg.h_u]).expand(samples, 3)
        device = torch.tensor([d, 0.0, 0.0]).expand(samples, 3)
        h_d = channels.direct_channel(
            channels.distance(uav, device), channels.complex_normal((samples,), None, "cpu"), cfg
        )
        uav_r = channels.with_height(ris[:2], cfg.h_u).expand(samples, 3)
        device_r = (ris * torch.tensor([1.0, 1.0, 0.0]) + torch.tensor([d, 0.0, 0.0])).expand(samples, 1, 3)
        h_ur = channels.uav_ris_channel(uav_r, ris, cfg)
        h_rd = channels.ris_device_channel(
            ris.expand(samples, 3), device_r, channels.complex_normal((samples, 1, cfg.n_elements), None, "cpu"), cfg
        )
        cascade = channels.cascade_coefficients(h_rd, h_ur)[:, 0]
        zero = torch.zeros(samples, dtype=cascade.dtype)
        reflection = configure("optimal", zero, cascade, cfg.bits, cfg.ao_iters, None)
        gains = {"direct": h_d.abs().square(), "ris": channels.effective_gain(zero, cascade, reflection)}
        cells = []
        for g in gains.values():
            rate = cfg.bandwidth * torch.log2(1 + cfg.p_d * g / cfg.sigma2)
            energy = 0.5 * harvested_power(cfg.p_u * g, cfg)
            cells += [f"{rate.mean().item() / 1e6:.3g}", f"{energy.mean().item():.3g}"]
        lines.append(f"| {d:.0f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=64)
    args = parser.parse_args()
    n = args.episodes
    defaults = SystemConfig()
    print(
        f"Defaults: z_min = {defaults.z_min:g} bit, e_max = {defaults.e_max:g} J, omega = {defaults.omega:g} J; "
        f"{n} episodes each."
    )
    print(
        table(
            "UAV altitude (greedy, phase ao vs off)",
            [
                (f"h_u={h:g}, phase={ph}", evaluate("greedy", n, h_u=h, phase=ph))
                for h in (10.0, 15.0)
                for ph in ("ao", "off")
            ],
        )
    )
    print(table("Decisions matter (default scenario)", [(p, evaluate(p, n)) for p in ("greedy", "random", "fixed")]))
    print(
        table(
            "The RIS matters (greedy)",
            [(f"phase={ph}", evaluate("greedy", n, phase=ph)) for ph in ("ao", "optimal", "off")],
        )
    )
    print(
        table(
            "Z_min sweep (greedy)",
            [(f"z_min={z:g}", evaluate("greedy", n, z_min=z)) for z in (3e3, 1e4, 3e4, 1e5, 3e5)],
        )
    )
    print(
        table(
            "E_max sweep (greedy)",
            [(f"e_max={e:g}", evaluate("greedy", n, e_max=e)) for e in (5e-7, 1e-6, 2e-6, 5e-6, 1e-5)],
        )
    )
    print(link_budget())


if __name__ == "__main__":
    main()

"""``ris-rollout``: run a heuristic policy on a batch of RIS-UAV episodes, print the metrics
and save the trajectory of the first episode.

    ris-rollout --policy greedy --episodes 16 --out runs/rollout
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from .envs import RISUAVEnv, SystemConfig
from .metrics import episode_metrics
from .plotting import plot_trajectory
from .policies import FixedPolicy, GreedyPolicy, RandomPolicy

POLICIES = {"greedy": (GreedyPolicy, "ao"), "random": (RandomPolicy, "random"), "fixed": (FixedPolicy, "fixed")}


def rollout(policy: str, episodes: int, seed: int, config: SystemConfig | None = None):
    """Roll ``episodes`` episodes of a heuristic policy in one batched env; returns (env, rollout)."""
    policy_cls, phase = POLICIES[policy]
    config = config if config is not None else SystemConfig(phase=phase)
    env = RISUAVEnv(config, batch_size=(episodes,), seed=seed)
    with torch.no_grad():
        data = env.rollout(config.n_slots, policy_cls(env))
    return env, data


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Roll out a heuristic policy on the RIS-UAV model.")
    parser.add_argument("--policy", choices=sorted(POLICIES), default="greedy")
    parser.add_argument("--episodes", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/rollout"))
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes={args.episodes} is invalid: allowed >= 1")
    env, data = rollout(args.policy, args.episodes, args.seed)
    summary = episode_metrics(data)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    start = data["uav_position"][0, :1]
    path = torch.cat([start, data["next", "uav_position"][0]])
    plot_trajectory(path, env.device_positions[0], env.config, args.out / "trajectory.png",
                    title=f"{args.policy}: episode 0", uploads=data["next", "uploaded"][0])
    print(json.dumps(summary, indent=2))
    print(f"wrote {args.out / 'summary.json'} and {args.out / 'trajectory.png'}")


if __name__ == "__main__":
    main()

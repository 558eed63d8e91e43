"""Train P-DQN (or MP-DQN) with prioritised replay on your own hybrid-action gymnasium env.

The recipe, in a plain TorchRL loop:

1. write a gymnasium env whose action space is ``Tuple(Discrete(K), Tuple(Box(p_1), ...))``
   (here :class:`PointGoalEnv`) and wrap it with :class:`ris_torchrl.envs.hybrid_gym.HybridGymEnv`;
2. build the actor, critic and greedy policy from the env's specs with ``make_pdqn_modules``
   and add ``HybridEGreedyModule`` for exploration;
3. collect with TorchRL's ``Collector`` into ``make_replay_buffer(prioritized=True)``;
4. learn with ``PDQNLoss`` through a ``Learner`` (the update step of ``ris-train``): two Adam
   optimisers, soft target updates, the new priorities written back, beta annealed to 1.

Run ``python docs/tutorials/pdqn_custom_env.py --frames 20000`` (about a minute on one CPU core;
random actions score about -1.3); add ``--multipass`` for MP-DQN. It prints the episode returns
as it learns and ends with the greedy return over 20 episodes: 1.25 at the default seed 0, and
1.74, 1.64, 2.06, 1.81 with ``--seed 1`` to ``--seed 4`` (2026-12-24, 52-60 s each).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.envs import RewardSum, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from ris_torchrl.envs.hybrid_gym import HybridGymEnv
from ris_torchrl.learner import Learner
from ris_torchrl.modules import HybridEGreedyModule, make_pdqn_modules
from ris_torchrl.objectives import PDQNLoss
from ris_torchrl.replay import make_replay_buffer


class PointGoalEnv(gym.Env):
    """Reach a goal in the unit square, then grab it.

    Observation: agent position and goal position, ``Box(-1, 1, (4,))``. Actions:

    * ``0`` move by (dx, dy) in [-0.25, 0.25]^2; reward: the distance gained minus 0.01;
    * ``1`` grab with radius r in [0.05, 0.5]; if the goal is within r the episode ends with
      reward 1 - r (a tight grab pays more), else the grab costs 0.1.

    Episodes are truncated after 30 steps.
    """

    max_steps = 30

    def __init__(self):
        self.observation_space = spaces.Box(-1, 1, (4,), dtype=np.float32)
        self.action_space = spaces.Tuple(
            (
                spaces.Discrete(2),
                spaces.Tuple((spaces.Box(-0.25, 0.25, (2,)), spaces.Box(0.05, 0.5, (1,)))),
            )
        )

    def _observation(self):
        return np.concatenate([self.position, self.goal]).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.position, self.goal = self.np_random.uniform(-1, 1, (2, 2))
        self.steps = 0
        return self._observation(), {}

    def step(self, action):
        discrete, (move, radius) = action
        distance = np.linalg.norm(self.goal - self.position)
        terminated = False
        if discrete == 0:
            self.position = np.clip(self.position + move, -1, 1)
            reward = distance - np.linalg.norm(self.goal - self.position) - 0.01
        elif distance <= radius[0]:
            reward, terminated = 1.0 - radius[0], True
        else:
            reward = -0.1
        self.steps += 1
        truncated = self.steps >= self.max_steps and not terminated
        return self._observation(), float(reward), terminated, truncated, {}


def make_env(seed: int) -> TransformedEnv:
    env = TransformedEnv(HybridGymEnv(PointGoalEnv()), RewardSum())
    env.set_seed(seed)
    return env


def evaluate(env, policy, episodes: int) -> float:
    """Mean undiscounted return of the greedy policy."""
    returns = []
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        for _ in range(episodes):
            rollout = env.rollout(PointGoalEnv.max_steps, policy)
            returns.append(rollout["next", "reward"].sum().item())
    return float(np.mean(returns))


def main(
    total_frames: int = 20_000,
    *,
    multipass: bool = False,
    seed: int = 0,
    frames_per_batch: int = 32,
    learning_starts: int = 500,
    updates_per_batch: int = 8,
    batch_size: int = 128,
    eval_episodes: int = 20,
) -> dict:
    """Trains P-DQN (MP-DQN if ``multipass``) and returns the greedy policy's mean return."""
    torch.manual_seed(seed)
    env = make_env(seed)
    modules = make_pdqn_modules(env.observation_spec, env.action_spec, multipass=multipass, param_sizes=(2, 1))
    exploration = HybridEGreedyModule(
        env.action_spec,
        eps_init=1.0,
        eps_end=0.05,
        annealing_num_steps=total_frames // 2,
        param_noise_std=0.1,
    )
    loss = PDQNLoss(modules.actor, modules.critic, inverting_gradients=True)
    loss.make_value_estimator(gamma=0.95)
    buffer = make_replay_buffer(10_000, batch_size, alpha=0.6, beta=0.4, generator=torch.Generator().manual_seed(seed))
    learner = Learner.adam(
        loss,
        buffer,
        critic_lr=1e-3,
        actor_lr=1e-4,
        tau=0.01,
        grad_clip=10.0,
        beta_steps=total_frames // frames_per_batch * updates_per_batch,
    )
    collector = Collector(
        env,
        TensorDictSequential(modules.policy, exploration),
        frames_per_batch=frames_per_batch,
        total_frames=total_frames,
        auto_register_policy_transforms=False,  # the policy needs no env transform
    )
    frames = updates = 0
    losses = {}
    for iteration, data in enumerate(collector):
        frames += data.numel()
        learner.store(data)
        exploration.step(data.numel())
        if len(buffer) < learning_starts:
            continue
        losses = learner.learn(updates_per_batch)
        updates += updates_per_batch
        finished = data["next", "done"].squeeze(-1)
        if iteration % 50 == 0 and finished.any():
            episode_return = data["next", "episode_reward"][finished].mean().item()
            print(
                f"frames {frames:6d}  epsilon {exploration.eps.item():.2f}  "
                f"episode return {episode_return:6.2f}  loss {losses['loss_value']:.4f}"
            )
    collector.shutdown()
    eval_return = evaluate(env, modules.policy, eval_episodes)
    print(f"greedy return over {eval_episodes} episodes: {eval_return:.2f}")
    return {"eval_return": eval_return, "updates": updates, "policy": modules.policy}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20_000, help="environment frames")
    parser.add_argument("--multipass", action="store_true", help="MP-DQN's multi-pass critic")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)  # small networks: one CPU thread avoids oversubscription
    main(args.frames, multipass=args.multipass, seed=args.seed)

"""Milliseconds per gradient update of the library's `Learner` against a plain-PyTorch update of
the same networks, for P-DQN and MP-DQN on the RIS-UAV specs, in one run.

    python benchmarks/update_step.py [--updates 200] [--batch 128] [--threads 1]

Both sides take the same step: sample a batch of 128 transitions, the TD(0) value loss through
target networks, the actor loss -sum_k Q through the critic, one Adam step per network,
gradient clipping, Polyak targets. The library side samples from the PER buffer and writes
the priorities (its update alone is timed too); the plain side draws uniform indices and is
written here without TensorDict or TorchRL (the reference the library's update is held to).
"""

from __future__ import annotations

import argparse
import copy
import time

import torch
from omegaconf import OmegaConf

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.agents import build_agent, build_modules
from ris_torchrl.replay import make_replay_buffer

CONF = "ris_torchrl/conf"


def filled_buffer(algo, env, batch: int):
    """A buffer of 20 rollouts' transitions and the agent learning from it."""
    buffer = make_replay_buffer(20 * env.batch_size[0] * 8, batch, prioritized=True)
    agent = build_agent(algo, env, buffer, anneal_frames=1, beta_steps=10**6)
    for _ in range(20):
        agent.learner.store(env.rollout(8, agent.policy, break_when_any_done=False))
    return agent


def library_ms(agent, updates: int) -> tuple[float, float]:
    """Milliseconds per `Learner.learn` step (sample, update, priorities) and per
    `Learner.update` alone on batches sampled beforehand (the share of the PER buffer is the
    difference)."""
    learner = agent.learner
    learner.learn(10)  # warm-up
    start = time.perf_counter()
    learner.learn(updates)
    learn = 1e3 * (time.perf_counter() - start) / updates
    batches = [learner.buffer.sample() for _ in range(updates)]
    start = time.perf_counter()
    for batch in batches:
        learner.update(batch)
    return learn, 1e3 * (time.perf_counter() - start) / updates


def plain_ms(algo, env, agent, updates: int, batch: int) -> float:
    """The same update in plain PyTorch on fresh networks of the same architecture, on tensors
    sampled uniformly from the agent's buffer."""
    gamma, tau = algo.gamma, algo.tau
    modules = build_modules(algo, env)
    actor, critic = modules.actor.module, modules.critic.module
    actor_target, critic_target = copy.deepcopy(actor), copy.deepcopy(critic)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=1e-4)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=1e-3)
    data = agent.learner.buffer[:]
    obs, params = data["observation"], data["action", "params"]
    discrete, reward = data["action", "discrete"], data["next", "reward"].squeeze(-1)
    next_obs, terminated = data["next", "observation"], data["next", "terminated"].squeeze(-1).float()

    def step():
        index = torch.randint(obs.shape[0], (batch,))
        with torch.no_grad():
            next_q = critic_target(next_obs[index], actor_target(next_obs[index])).max(-1).values
            target = reward[index] + gamma * (1 - terminated[index]) * next_q
        q = critic(obs[index], params[index]).gather(-1, discrete[index].long().unsqueeze(-1)).squeeze(-1)
        value_loss = (q - target).square().mean()
        critic_opt.zero_grad()
        value_loss.backward()
        torch.nn.utils.clip_grad_norm_(critic.parameters(), 10.0)
        critic_opt.step()
        for p in critic.parameters():
            p.requires_grad_(False)
        actor_loss = -critic(obs[index], actor(obs[index])).sum(-1).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        for p in critic.parameters():
            p.requires_grad_(True)
        torch.nn.utils.clip_grad_norm_(actor.parameters(), 10.0)
        actor_opt.step()
        with torch.no_grad():
            for net, target_net in ((actor, actor_target), (critic, critic_target)):
                for p, t in zip(net.parameters(), target_net.parameters()):
                    t.lerp_(p, tau)

    for _ in range(10):
        step()
    start = time.perf_counter()
    for _ in range(updates):
        step()
    return 1e3 * (time.perf_counter() - start) / updates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=200)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    base = OmegaConf.load(f"{CONF}/algo/ipdqn.yaml")
    env = RISUAVEnv(SystemConfig(phase="optimal"), batch_size=(11,), seed=0)
    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), batch {args.batch}, networks "
        f"{list(base.hidden_sizes)}, {args.updates} updates\n"
    )
    print("| critic | Learner.learn step (ms) | its update alone (ms) | plain PyTorch (ms) | ratio |")
    print("| --- | --- | --- | --- | --- |")
    for multipass in (False, True):
        algo = OmegaConf.merge(base, {"multipass": multipass, "batch_size": args.batch})
        agent = filled_buffer(algo, env, args.batch)
        ours, update = library_ms(agent, args.updates)
        plain = plain_ms(algo, env, agent, args.updates, args.batch)
        name = "multi-pass (MP-DQN)" if multipass else "joint (P-DQN)"
        print(f"| {name} | {ours:.2f} | {update:.2f} | {plain:.2f} | {ours / plain:.2f} |")


if __name__ == "__main__":
    main()

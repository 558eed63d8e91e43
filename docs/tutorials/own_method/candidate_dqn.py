"""DQN over Greedy's candidate actions, a method of your own for ``ris-train``: TorchRL's
``DQNLoss``, ``QValueActor``, ``EGreedyModule``, ``ReplayBuffer`` and ``Collector`` on the
`ris_torchrl.transforms.CandidateActions` env, with nothing of ris-torchrl's learners.

The class implements `ris_torchrl.method.LearningMethod`: the run harness builds it from the run
(``CandidateDQN(run)``), calls `train_generation` once per generation, evaluates the parameters
`current` returns through `make_policy`, and checkpoints `state_dict`. Its YAML
(``conf/algo/candidate_dqn.yaml``) names it in ``algo.method``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import TransformedEnv
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, SoftUpdate

from ris_torchrl.envs import RISUAVEnv
from ris_torchrl.method import MethodSettings
from ris_torchrl.objectives import learning_reward
from ris_torchrl.rules import BOOLEAN, GAMMA, HIDDEN_SIZES, REWARD_SCALE, number, setting
from ris_torchrl.transforms import CandidateActions, candidate_policy

OBSERVATION = "candidate_observation"  # CandidateActions' flat features of the state and the candidates
STORED = [OBSERVATION, "action", ("next", OBSERVATION), ("next", "reward"), ("next", "done"), ("next", "terminated")]


def q_actor(env: TransformedEnv, hidden_sizes) -> QValueActor:
    """Q-values of the K candidates from the candidates' features; the argmax is the action."""
    spec, width = env.action_spec_unbatched, env.observation_spec[OBSERVATION].shape[-1]
    net = MLP(in_features=width, out_features=spec.space.n, num_cells=list(hidden_sizes), device=env.device)
    return QValueActor(net, in_keys=[OBSERVATION], spec=spec)


@dataclass
class CandidateDQNSettings(MethodSettings):
    """``algo.*`` of the method (its YAML): each field's type and allowed range."""

    hidden_sizes: list[int] = setting(HIDDEN_SIZES)
    lr: float = setting(number(0, low_open=True))
    gamma: float = setting(GAMMA)
    tau: float = setting(number(0, 1, low_open=True))
    eps_end: float = setting(number(0, 1))
    reward_scale: float = setting(REWARD_SCALE)
    aoi_shaping: bool = setting(BOOLEAN)


class CandidateDQN:
    """DQN over the K = N + 2 candidates: each generation ``trainer.envs`` episodes with
    epsilon-greedy exploration into a replay buffer, then ``trainer.updates_per_generation``
    DQN steps with a soft target update."""

    settings = CandidateDQNSettings  # its algo.* keys: ris-train refuses a bad value before the run starts

    def __init__(self, run):
        cfg, trainer, self.algo = run.cfg, run.trainer, run.algo
        base = RISUAVEnv(run.system, batch_size=(trainer.envs,), device=cfg.device, seed=cfg.seed)
        self.env = TransformedEnv(base, CandidateActions())
        self.actor = q_actor(self.env, self.algo.hidden_sizes)
        frames = trainer.envs * run.system.n_slots
        anneal = max(1, int(trainer.explore_fraction * trainer.generations * frames))
        spec = self.env.action_spec_unbatched
        self.exploration = EGreedyModule(spec, 1.0, self.algo.eps_end, anneal)
        self.collector = Collector(
            self.env, TensorDictSequential(self.actor, self.exploration), frames_per_batch=frames,
            total_frames=-1, reset_at_each_iter=True, auto_register_policy_transforms=False,
        )  # fmt: skip
        self.loss = DQNLoss(self.actor, action_space=spec, delay_value=True)
        self.loss.make_value_estimator(gamma=self.algo.gamma)
        self.target = SoftUpdate(self.loss, tau=self.algo.tau)
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=self.algo.lr)
        storage = LazyTensorStorage(trainer.replay_capacity)  # allocated at the first extend, for STORED only
        self.buffer = ReplayBuffer(storage=storage, batch_size=trainer.batch_size)
        self.updates, self.learning_starts = trainer.updates_per_generation, trainer.learning_starts
        self.batches = None  # the collector's iterator, started by the first generation (after a resume)

    def train_generation(self, generation: int) -> tuple[dict, dict[str, float]]:
        if self.batches is None:
            self.batches = iter(self.collector)
        tic = time.perf_counter()
        batch = next(self.batches)  # trainer.envs whole episodes
        returns = batch["next", "reward"].sum((-2, -1))  # the env's reward: the fitness
        batch["next", "reward"] = learning_reward(batch, self.algo)  # scaled, AoI-shaped
        self.buffer.extend(batch.reshape(-1).select(*STORED))
        self.exploration.step(batch.numel())
        rollout_s = time.perf_counter() - tic

        tic = time.perf_counter()
        losses = []
        for _ in range(self.updates if len(self.buffer) >= self.learning_starts else 0):
            loss = self.loss(self.buffer.sample())["loss"]
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
            self.target.step()
            losses.append(loss.detach())
        update_s = time.perf_counter() - tic
        logged = {"loss_value": torch.stack(losses).mean().item()} if losses else {}
        row = {"generation": generation, "mean_fitness": returns.mean().item(), "epsilon": self.exploration.eps.item(),
               "rollout_s": rollout_s, "update_s": update_s, **logged}  # fmt: skip
        return row, logged

    def current(self) -> dict[str, TensorDict]:
        return {"actor": TensorDict.from_module(self.actor).data.clone(), "critic": TensorDict()}

    @staticmethod
    def policy_factory(algo, env=None):
        """``params -> (env -> policy)``: the greedy Q policy acting on a plain `RISUAVEnv`."""

        def make(params):
            def on(env):
                actor = q_actor(TransformedEnv(env, CandidateActions()), algo.hidden_sizes)
                params["actor"].to_module(actor)
                return candidate_policy(env, actor)  # acts on the plain env: candidates, index, action

            return on

        return make

    def make_policy(self, params):
        return self.policy_factory(self.algo)(params)

    def state_dict(self) -> dict:
        agent = {"loss": self.loss.state_dict(), "optimizer": self.optimizer.state_dict(),
                 "exploration": self.exploration.state_dict(), "buffer": self.buffer.state_dict()}  # fmt: skip
        return {"agent": agent, "env_generator": self.env.base_env.generator.get_state()}

    def load_state_dict(self, state: dict) -> None:
        agent = state["agent"]
        self.loss.load_state_dict(agent["loss"])
        self.optimizer.load_state_dict(agent["optimizer"])
        self.exploration.load_state_dict(agent["exploration"])
        self.buffer.load_state_dict(agent["buffer"])
        self.env.base_env.generator.set_state(state["env_generator"])

    def parameters(self):
        return self.loss.parameters()

    def progress(self, row: dict) -> dict[str, str]:
        return {"mean": f"{row['mean_fitness']:.0f}", "eps": f"{row['epsilon']:.2f}"}

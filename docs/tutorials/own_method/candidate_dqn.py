"""DQN over Greedy's candidate actions, a method of your own for ``ris-train``: TorchRL's
``DQNLoss``, ``QValueActor``, ``EGreedyModule``, ``ReplayBuffer`` and ``Collector`` on the
`ris_torchrl.transforms.CandidateActions` env, with nothing of ris-torchrl's learners.

The class subclasses `ris_torchrl.method.LearningMethod`: the run harness builds it from its
typed settings, the system and the seed, calls `collect` and `update` once per generation (timing
both and writing the row they share), evaluates the parameters `current` returns through
`make_policy`, and checkpoints `state_dict`. Its YAML (``conf/algo/candidate_dqn.yaml``) names it
in ``algo.method``.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import TransformedEnv
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, SoftUpdate

from ris_torchrl.collectors import episodes_collector
from ris_torchrl.envs import RISUAVEnv
from ris_torchrl.method import LearningMethod
from ris_torchrl.objectives import learning_reward
from ris_torchrl.rules import BOOLEAN, GAMMA, HIDDEN_SIZES, REWARD_SCALE, number, setting
from ris_torchrl.schemas import MethodSettings, ReplayTrainerSettings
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


class CandidateDQN(LearningMethod):
    """DQN over the K = N + 2 candidates: each generation ``trainer.envs`` episodes with
    epsilon-greedy exploration into a replay buffer, then ``trainer.updates_per_generation``
    DQN steps with a soft target update."""

    settings = CandidateDQNSettings  # its algo.* keys: ris-train refuses a bad value before the run starts
    trainer_settings = ReplayTrainerSettings  # the trainer.* keys it reads (a replay buffer's among them)

    def __init__(self, algo, trainer, system, seed, device="cpu"):
        super().__init__(algo, trainer, system, seed, device)
        base = RISUAVEnv(system, batch_size=(trainer.envs,), device=device, seed=seed)
        self.env = TransformedEnv(base, CandidateActions())
        self.actor = q_actor(self.env, algo.hidden_sizes)
        frames = trainer.envs * system.n_slots
        anneal = max(1, int(trainer.explore_fraction * trainer.generations * frames))
        spec = self.env.action_spec_unbatched
        self.exploration = EGreedyModule(spec, 1.0, algo.eps_end, anneal)
        self.collector = episodes_collector(self.env, TensorDictSequential(self.actor, self.exploration))
        self.loss = DQNLoss(self.actor, action_space=spec, delay_value=True)
        self.loss.make_value_estimator(gamma=algo.gamma)
        self.target = SoftUpdate(self.loss, tau=algo.tau)
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=algo.lr)
        storage = LazyTensorStorage(trainer.replay_capacity)  # allocated at the first extend, for STORED only
        self.buffer = ReplayBuffer(storage=storage, batch_size=trainer.batch_size)
        self.batches = None  # the collector's iterator, started by the first generation (after a resume)

    def collect(self):
        """``trainer.envs`` whole episodes, the env's own rewards."""
        if self.batches is None:
            self.batches = iter(self.collector)
        return next(self.batches)

    def update(self, batch) -> dict[str, float]:
        """Store the episodes with the learning reward, then the DQN steps."""
        batch["next", "reward"] = learning_reward(batch, self.algo)  # scaled, AoI-shaped
        self.buffer.extend(batch.reshape(-1).select(*STORED))
        self.exploration.step(batch.numel())
        losses = []
        for _ in range(self.trainer.updates_per_generation if len(self.buffer) >= self.trainer.learning_starts else 0):
            loss = self.loss(self.buffer.sample())["loss"]
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
            self.target.step()
            losses.append(loss.detach())
        logged = {"epsilon": self.exploration.eps.item()}
        return logged | ({"loss_value": torch.stack(losses).mean().item()} if losses else {})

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

    def state_dict(self) -> dict:
        agent = {
            "loss": self.loss.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "exploration": self.exploration.state_dict(),
            "buffer": self.buffer.state_dict(),
        }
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

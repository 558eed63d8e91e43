"""The rollout planner: one step of policy improvement over Greedy by simulation (Bertsekas's
rollout algorithm), a non-learning reference that uses the simulator at decision time."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase

from ..envs.ris_uav import RISUAVEnv
from ..rules import check, integer, one_of, rules_of, setting
from ..schemas import MethodSettings
from .heuristics import GreedyCandidates, GreedyPolicy, _HeuristicPolicy

ROLLOUT_SCORES = ("reward", "aoi")
STATE_KEYS = ("uav_position", "aoi", "energy", "slot")


@dataclass
class RolloutSettings(MethodSettings):
    """``algo.*`` of the rollout planner (``conf/algo/rollout.yaml``)."""

    horizon: int = setting(integer(1, 10**6))
    samples: int = setting(integer(1, 65536))
    score: str = setting(one_of(*ROLLOUT_SCORES))


class RolloutPolicy(_HeuristicPolicy):
    """At every slot, simulate each of `GreedyCandidates`' K actions followed by Greedy for
    ``horizon - 1`` more slots, ``samples`` times, in a private copy of the env (from the state
    ``uav_position``, ``aoi``, ``energy``, ``slot``; its own generator), and take the candidate of
    the best mean score: the env's reward summed over the horizon (``score="reward"``) or minus
    the mean AoI summed (``"aoi"``); slots past the episode's end do not count.

    Every candidate's simulation replays the same random stream (common random numbers: the same
    fading, AO starts and random phases), so candidates are compared on the same draws. Episodes
    and samples are one batch of the private env; the K candidates run one after another. The
    cost is K x horizon env steps of batch episodes x samples per slot.
    """

    in_keys = list(STATE_KEYS)
    settings = RolloutSettings

    @staticmethod
    def options(algo, seed: int) -> dict:
        return {"horizon": algo.horizon, "samples": algo.samples, "score": algo.score, "seed": seed}

    def __init__(
        self,
        env: RISUAVEnv,
        horizon: int = 20,
        samples: int = 16,
        score: str = "reward",
        seed: int | None = None,
        margin: float = 2.0,
    ):
        super().__init__(env)
        rules = rules_of(self.settings)
        for name, value in (("horizon", horizon), ("samples", samples), ("score", score)):
            check(name, value, rules[name])
        self.horizon, self.samples, self.score, self.margin = horizon, samples, score, margin
        self.candidates = GreedyCandidates(env, margin=margin)
        self.generator = torch.Generator(device=env.device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)
        self._simulator = None

    def simulator(self, batch: torch.Size) -> tuple[RISUAVEnv, GreedyPolicy]:
        """The private env of batch ``batch`` (episodes, samples) with the env's current layout
        (resampled layouts change at resets), and Greedy on it."""
        fresh = self._simulator is None or self._simulator[0].batch_size != batch
        if fresh:
            sim = RISUAVEnv(self.config, batch_size=batch, device=self.env.device)
            sim.generator = self.generator
            self._simulator = sim, GreedyPolicy(sim, margin=self.margin)
        if fresh or not self.env.shares_layout:
            ris = self.env.ris_positions.unsqueeze(-3).expand(*batch, -1, -1) if self.config.resample_ris else None
            self._simulator[0].set_layout(self.env.device_positions.unsqueeze(-3).expand(*batch, -1, -1), ris)
        return self._simulator

    def scores(self, tensordict: TensorDictBase, discrete: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Mean simulated score (..., K) of each candidate action."""
        batch = (*tensordict.batch_size, self.samples)
        sim, greedy = self.simulator(torch.Size(batch))
        start = tensordict.select(*STATE_KEYS).unsqueeze(-1).expand(*batch).clone()
        stream = self.generator.get_state()
        scores = []
        for k in range(discrete.shape[-1]):
            self.generator.set_state(stream)  # common random numbers
            state = start.clone()
            state["action", "discrete"] = discrete[..., k, None].expand(*batch)
            state["action", "params"] = params[..., k, None, :].expand(*batch, params.shape[-1])
            total = torch.zeros(batch, device=discrete.device)
            for step in range(self.horizon):
                if step:
                    state = greedy(state)
                alive = state["slot"] < self.config.n_slots
                after = sim.step(state)["next"]
                gain = after["reward"].squeeze(-1) if self.score == "reward" else -after["aoi_mean"]
                total += torch.where(alive, gain, torch.zeros_like(gain))
                state = after.select(*STATE_KEYS)
            scores.append(total.mean(-1))
        return torch.stack(scores, -1)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the candidate action of the best simulated score."""
        discrete, params = self.candidates(tensordict)
        best = self.scores(tensordict, discrete, params).argmax(-1, keepdim=True)
        tensordict["action", "discrete"] = discrete.gather(-1, best).squeeze(-1)
        tensordict["action", "params"] = params.gather(-2, best[..., None].expand(*best.shape, params.shape[-1]))[
            ..., 0, :
        ]
        return tensordict

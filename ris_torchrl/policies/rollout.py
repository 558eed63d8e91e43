"""The rollout planner: one step of policy improvement over a base policy by simulation
(Bertsekas's rollout algorithm), a non-learning reference that uses the simulator at decision
time. The base is Greedy, an AoI index policy or a trained run's returned policy."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase

from .. import checkpoint
from ..envs.config import PHASE_CONTROLLERS
from ..envs.ris_uav import RISUAVEnv
from ..rules import check, integer, nullable, one_of, rules_of, setting
from ..saved_runs import check_runs_on, saved_run, trained_policy
from ..schemas import MethodSettings
from .candidates import GreedyCandidates
from .heuristics import GreedyPolicy, RulePolicy
from .index import MaxWeightPolicy, WhittlePolicy

ROLLOUT_SCORES = ("reward", "aoi")
STATE_KEYS = ("uav_position", "aoi", "energy", "slot")
# the heuristics a planner can build on by name (``algo.base``), each with Greedy's margin
HEURISTIC_BASES = {"greedy": GreedyPolicy, "max_weight": MaxWeightPolicy, "whittle": WhittlePolicy}
BASE = (
    lambda v: isinstance(v, str) and (v in HEURISTIC_BASES or checkpoint.holds_run(v)),
    f"one of {', '.join(HEURISTIC_BASES)} or a trained run's directory",
)


def base_policy(base: str, env: RISUAVEnv, margin: float = 2.0) -> Callable[[RISUAVEnv], Callable]:
    """``env -> policy`` of ``algo.base``: a heuristic by name (with ``margin``), or the policy a
    trained run returned, checked to run on ``env``'s device count."""
    if base in HEURISTIC_BASES:
        return lambda sim: HEURISTIC_BASES[base](sim, margin=margin)
    state, trained, _ = saved_run(base)
    check_runs_on(env.config.n_devices, trained)
    return trained_policy(state, trained)


@dataclass
class RolloutSettings(MethodSettings):
    """``algo.*`` of the rollout planner (``conf/algo/rollout.yaml``)."""

    base: str = setting(BASE, absent="greedy")
    sim_phase: str | None = setting(nullable(one_of(*PHASE_CONTROLLERS)), absent=None)
    horizon: int = setting(integer(1, 10**6))
    samples: int = setting(integer(1, 65536))
    score: str = setting(one_of(*ROLLOUT_SCORES))


class RolloutPolicy(RulePolicy):
    """At every slot, simulate each candidate action followed by the base policy ``base`` for
    ``horizon - 1`` more slots (``horizon >= T``: to the episode's end), ``samples`` times, in a
    private copy of the env (from the state ``uav_position``, ``aoi``, ``energy``, ``slot``; its own
    generator; its RIS phases by ``sim_phase``, None for the env's own controller), and take the
    candidate of the best mean score: the env's reward summed over the horizon
    (``score="reward"``) or minus the mean AoI summed (``"aoi"``); no slot past the episode's end
    is simulated. The candidates are `GreedyCandidates`' K = N + 2 actions, after the base's
    own action when the base is not Greedy (Greedy's is the first of them), so the planner can
    always keep to its base.

    Every candidate's simulation replays the same random stream (common random numbers: the same
    fading, AO starts and random phases), so candidates are compared on the same draws. Episodes
    and samples are one batch of the private env; the candidates run one after another. The
    cost is (K or K + 1) x horizon base decisions and env steps of batch episodes x samples per slot.
    """

    in_keys = list(STATE_KEYS)
    settings = RolloutSettings

    @staticmethod
    def options(algo, seed: int) -> dict:
        keys = ("base", "sim_phase", "horizon", "samples", "score")
        return {key: getattr(algo, key) for key in keys} | {"seed": seed}

    def __init__(
        self,
        env: RISUAVEnv,
        base: str = "greedy",
        sim_phase: str | None = None,
        horizon: int = 20,
        samples: int = 16,
        score: str = "reward",
        seed: int | None = None,
        margin: float = 2.0,
    ):
        super().__init__(env)
        rules = rules_of(self.settings)
        settings = {"base": base, "sim_phase": sim_phase, "horizon": horizon, "samples": samples, "score": score}
        for name, value in settings.items():
            check(name, value, rules[name])
        self.horizon, self.samples, self.score, self.margin = horizon, samples, score, margin
        self.sim_config = env.config if sim_phase is None else env.config.replace(phase=sim_phase)
        self.make_base = base_policy(base, env, margin)
        self.base_on_env = None if base == "greedy" else self.make_base(env)
        self.candidates = GreedyCandidates(env, margin=margin)
        self.generator = torch.Generator(device=env.device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)
        self._simulator = None

    def simulator(self, batch: torch.Size) -> tuple[RISUAVEnv, Callable]:
        """The private env of batch ``batch`` (episodes, samples) with the env's current layout
        (resampled layouts change at resets), and the base policy on it."""
        fresh = self._simulator is None or self._simulator[0].batch_size != batch
        if fresh:
            sim = RISUAVEnv(self.sim_config, batch_size=batch, device=self.env.device)
            sim.generator = self.generator
            self._simulator = sim, self.make_base(sim)
        if fresh or not self.env.shares_layout:
            ris = self.env.ris_positions.unsqueeze(-3).expand(*batch, -1, -1) if self.config.resample_ris else None
            self._simulator[0].set_layout(self.env.device_positions.unsqueeze(-3).expand(*batch, -1, -1), ris)
        return self._simulator

    def scores(self, tensordict: TensorDictBase, discrete: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Mean simulated score (..., K) of each candidate action."""
        batch = (*tensordict.batch_size, self.samples)
        sim, base = self.simulator(torch.Size(batch))
        start = tensordict.select(*STATE_KEYS).unsqueeze(-1).expand(*batch).clone()
        stream = self.generator.get_state()
        steps = min(self.horizon, self.config.n_slots - int(start["slot"].min()))  # none past the episode's end
        scores = []
        for k in range(discrete.shape[-1]):
            self.generator.set_state(stream)  # common random numbers
            state = start.clone()
            state["action", "discrete"] = discrete[..., k, None].expand(*batch)
            state["action", "params"] = params[..., k, None, :].expand(*batch, params.shape[-1])
            total = torch.zeros(batch, device=discrete.device)
            for step in range(steps):
                if step:
                    state = base(state)
                alive = state["slot"] < self.config.n_slots
                after = sim.step(state)["next"]
                gain = after["reward"].squeeze(-1) if self.score == "reward" else -after["aoi_mean"]
                total += torch.where(alive, gain, torch.zeros_like(gain))
                state = after  # the whole step output: a trained base reads its observation
            scores.append(total.mean(-1))
        return torch.stack(scores, -1)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Write the candidate action of the best simulated score."""
        discrete, params = self.candidates(tensordict)
        if self.base_on_env is not None:  # the base's own action first
            own = self.base_on_env(tensordict.clone())
            discrete = torch.cat([own["action", "discrete"][..., None], discrete], -1)
            params = torch.cat([own["action", "params"][..., None, :], params], -2)
        best = self.scores(tensordict, discrete, params).argmax(-1, keepdim=True)
        tensordict["action", "discrete"] = discrete.gather(-1, best).squeeze(-1)
        tensordict["action", "params"] = params.gather(-2, best[..., None].expand(*best.shape, params.shape[-1]))[
            ..., 0, :
        ]
        return tensordict

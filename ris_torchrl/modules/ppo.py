"""Policy and value modules of hybrid PPO (``algo=hppo``) for any hybrid-action env.

The policy (H-PPO, Fan et al. 2019) is a TorchRL ``ProbabilisticActor`` over a
``CompositeDistribution``: a categorical over the K discrete actions and a tanh-bounded Gaussian
over all P parameters, from one network with a state-independent log-std. Only the chosen
action's block reaches the env, so the parameters' log-probability and entropy count that block
alone (`ris_torchrl.modules.hybrid_distribution.ChosenBlockTanhNormal`): at collection
(`MaskedLogProb`, after the actor, writes the chosen block) and in TorchRL's ``ClipPPOLoss``
(which reads it from the batch) through the same distribution.

The ``candidates`` structure replaces the hybrid action by a categorical over candidate actions
built by a rule (`ris_torchrl.policies.GreedyCandidates`); a fixed logit bias on candidate 0
(Greedy's own action) is the prior, and with the learned logits at zero the greedy policy is
exactly Greedy.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import (
    CompositeDistribution,
    TensorDictModule,
    TensorDictModuleBase,
    TensorDictSequential,
    composite_lp_aggregate,
)
from torch import distributions as D
from torch import nn
from torchrl.envs import ObservationNorm
from torchrl.modules import MLP, ProbabilisticActor, ValueOperator

from ..envs.ris_uav import PARAMS_PER_DEVICE
from .hybrid_distribution import BLOCK, ChosenBlockTanhNormal, chosen_block
from .layout import HybridActionLayout

DISCRETE, PARAMS = ("action", "discrete"), ("action", "params")
LOG_PROB_KEYS = [("action", "discrete_log_prob"), ("action", "params_log_prob")]
ENTROPY_KEYS = [("action", "discrete_entropy"), ("action", "params_entropy")]
CANDIDATE = ("action", "candidate")
MIN_INPUT_SCALE = 0.01  # floor of a normalised input's std: inputs lie in [0, 1], rare ones stay bounded


def require_component_log_probs() -> None:
    """A hybrid actor needs one log-prob per component (tensordict 0.14's default), which
    ``ClipPPOLoss`` sums into one joint ratio: ``ValueError`` where the process aggregates them."""
    if composite_lp_aggregate():
        raise ValueError(
            "composite_lp_aggregate()=True is invalid for the hybrid actor: allowed False (per-component "
            "log-probs; unset COMPOSITE_LP_AGGREGATE, or build and run it under set_composite_lp_aggregate(False))"
        )


class RunningInputNorm(ObservationNorm):
    """TorchRL's ``ObservationNorm`` (``(x - loc) / scale``) of a network's input ``in_key``,
    written to ``in_key + "_normalized"``, whose loc and scale follow the running mean and std of
    the inputs shown to `update` (the identity until then). The running sums are buffers, so they
    travel with the network's parameters (checkpoints, evaluation, exact resume)."""

    def __init__(self, in_key: str, size: int):
        keys = dict(in_keys=[in_key], out_keys=[f"{in_key}_normalized"])
        super().__init__(loc=torch.zeros(size), scale=torch.ones(size), standard_normal=True, **keys)
        for name in ("count", "total", "total_sq"):
            self.register_buffer(name, torch.zeros(() if name == "count" else size, dtype=torch.float64))

    @torch.no_grad()
    def update(self, inputs: torch.Tensor) -> None:
        """Add ``inputs`` (..., size) to the running sums (one per feature, over every leading
        dimension: samples, and tokens of a sample), then set loc and scale from them."""
        flat = inputs.reshape(-1, inputs.shape[-1]).double()
        self.count += flat.shape[0]
        self.total += flat.sum(0)
        self.total_sq += flat.square().sum(0)
        mean = self.total / self.count
        std = (self.total_sq / self.count - mean.square()).clamp_min(0.0).sqrt()
        self.loc.copy_(mean)
        self.scale.copy_(std.clamp_min(MIN_INPUT_SCALE))


def normalized_input(module: nn.Module, in_key: str, out_keys, size: int | None, wrapper=TensorDictModule):
    """``wrapper(module)`` (a ``TensorDictModule`` class) on ``in_key``, or, given the input's
    ``size``, on its `RunningInputNorm`."""
    if size is None:
        return wrapper(module, in_keys=[in_key], out_keys=out_keys)
    norm = RunningInputNorm(in_key, size)
    return TensorDictSequential(norm, wrapper(module, in_keys=norm.out_keys, out_keys=out_keys))


def input_norms(module: nn.Module) -> list[RunningInputNorm]:
    """The `RunningInputNorm` modules inside ``module``."""
    return [m for m in module.modules() if isinstance(m, RunningInputNorm)]


class HybridPolicyNet(nn.Module):
    """Observation (..., D) -> logits (..., K), Gaussian loc (..., P) and scale (..., P): one tanh
    MLP trunk, a linear head per output (initialised small, so the first policy is near
    uniform over K and mid-range in P), a learned state-independent log-std."""

    def __init__(self, in_features: int, layout: HybridActionLayout, hidden_sizes: Sequence[int], init_std: float):
        super().__init__()
        k, p = layout.num_actions, layout.num_params
        sizes = dict(in_features=in_features, out_features=hidden_sizes[-1], num_cells=list(hidden_sizes[:-1]))
        self.trunk = MLP(**sizes, activation_class=nn.Tanh, activate_last_layer=True)
        self.head = nn.Linear(hidden_sizes[-1], k + p)
        nn.init.orthogonal_(self.head.weight, gain=0.01)
        nn.init.zeros_(self.head.bias)
        self.log_std = nn.Parameter(torch.full((p,), float(torch.tensor(init_std).log())))
        self.k = k

    def forward(self, observation: torch.Tensor):
        out = self.head(self.trunk(observation))
        return out[..., : self.k], out[..., self.k :], self.log_std.exp().expand_as(out[..., self.k :])


class MaskedLogProb(TensorDictModuleBase):
    """After the actor at collection: write the chosen block (`BLOCK`) beside the distribution
    parameters the actor wrote, and rewrite the stored log-probs with the chosen block's alone
    (`ChosenBlockTanhNormal`; no second forward of the network)."""

    def __init__(self, actor: ProbabilisticActor, layout: HybridActionLayout):
        super().__init__()
        self.dist_module, self.layout = actor.module[-1], layout
        self.in_keys = [*actor.module[-1].in_keys, DISCRETE, PARAMS]
        self.out_keys = [*LOG_PROB_KEYS, BLOCK]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict[BLOCK] = chosen_block(self.layout, tensordict[DISCRETE])
        dist = self.dist_module.get_dist(tensordict)
        tensordict.update(dist.log_prob(tensordict.select(DISCRETE, PARAMS)))
        return tensordict


def make_hybrid_actor(
    net: nn.Module, in_key, layout: HybridActionLayout, norm_size: int | None = None
) -> ProbabilisticActor:
    """The hybrid policy of ``net`` (``in_key`` -> logits (..., K), loc and scale (..., P):
    `HybridPolicyNet` or `ris_torchrl.modules.attention.DeviceHybridNet`), behind a
    `RunningInputNorm` of ``norm_size`` inputs if given: writes ``("action", "discrete")``,
    ``("action", "params")`` and their log-probs (every parameter's until `MaskedLogProb`, which
    follows it when collecting, writes the chosen block; the loss reads it from the batch)."""
    require_component_log_probs()
    out_keys = [("dist", "discrete", "logits"), ("dist", "params", "loc"), ("dist", "params", "scale")]
    module = normalized_input(net, in_key, out_keys, norm_size)
    return ProbabilisticActor(
        module,
        in_keys={"params": "dist"},  # CompositeDistribution(params=...)
        out_keys=[DISCRETE, PARAMS],
        distribution_class=CompositeDistribution,
        distribution_kwargs={
            "distribution_map": {"discrete": D.Categorical, "params": ChosenBlockTanhNormal},
            "name_map": {"discrete": DISCRETE, "params": PARAMS},
            "extra_kwargs": {"params": {"low": layout.low, "high": layout.high}},
        },
        return_log_prob=True,
    )


class PriorLogits(nn.Module):
    """Logits of a candidate policy: an MLP's (last layer initialised at zero) plus a fixed bias
    ``prior`` on candidate 0."""

    def __init__(self, in_features: int, num_candidates: int, hidden_sizes: Sequence[int], prior: float):
        super().__init__()
        sizes = dict(in_features=in_features, out_features=num_candidates, num_cells=list(hidden_sizes))
        self.net = MLP(**sizes, activation_class=nn.Tanh)
        nn.init.zeros_(self.net[-1].weight)
        nn.init.zeros_(self.net[-1].bias)
        bias = torch.zeros(num_candidates)
        bias[0] = prior
        self.register_buffer("prior", bias)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.net(features) + self.prior


def make_candidate_actor(logits: nn.Module, in_key, norm_size: int | None = None) -> ProbabilisticActor:
    """A categorical policy over candidate actions with the logits of ``logits`` (``in_key`` ->
    (..., K): `PriorLogits` or `ris_torchrl.modules.attention.PointerLogits`), behind a
    `RunningInputNorm` of ``norm_size`` inputs if given: writes ``("action", "candidate")`` and
    its log-prob."""
    module = normalized_input(logits, in_key, ["logits"], norm_size)
    return ProbabilisticActor(
        module,
        in_keys=["logits"],
        out_keys=[CANDIDATE],
        distribution_class=D.Categorical,
        return_log_prob=True,
        log_prob_key=("action", "candidate_log_prob"),
    )


class FlatInput(TensorDictModuleBase):
    """The MLP networks' flat input ``out_key`` (the policy's ``"policy_input"``, the value's
    ``"value_input"``): the observation, then (``n_slots``) the slot as a fraction of the episode
    (values depend on the time left), then (``candidates``) per candidate its charging time / t_d
    and its device's AoI / T, and the one-hot device of candidate 0."""

    def __init__(self, n_slots: int | None = None, candidates=None, out_key: str = "policy_input"):
        super().__init__()
        self.n_slots, self.candidates, self.out_key = n_slots, candidates, out_key
        self.in_keys = ["observation"] + (["slot"] if n_slots else [])
        if candidates is not None:
            self.in_keys += ["uav_position", "aoi", "energy"]
        self.out_keys = [out_key] + (
            [("candidates", "discrete"), ("candidates", "params")] if candidates is not None else []
        )

    def in_features(self, observation_size: int) -> int:
        extra = 1 if self.n_slots else 0
        if self.candidates is not None:
            extra += 2 * self.candidates.size + self.candidates.config.n_devices
        return observation_size + extra

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        parts = [tensordict["observation"]]
        if self.n_slots:
            parts.append(tensordict["slot"].to(parts[0].dtype)[..., None] / self.n_slots)
        if self.candidates is not None:
            cfg = self.candidates.config
            discrete, params = self.candidates(tensordict)
            blocks = params.unflatten(-1, (cfg.n_devices, PARAMS_PER_DEVICE))
            index = discrete[..., None, None].expand(*discrete.shape, 1, PARAMS_PER_DEVICE)
            delta = blocks.gather(-2, index)[..., 0, 2]
            aoi = tensordict["aoi"].gather(-1, discrete) / cfg.n_slots
            greedy = nn.functional.one_hot(discrete[..., 0], cfg.n_devices).to(delta.dtype)
            parts += [delta / cfg.t_d, aoi, greedy]
            tensordict["candidates", "discrete"], tensordict["candidates", "params"] = discrete, params
        tensordict[self.out_key] = torch.cat(parts, -1)
        return tensordict


def make_value(
    observation_size: int, n_slots: int | None, hidden_sizes: Sequence[int], normalize: bool = False
) -> TensorDictSequential:
    """The state-value network V(s) (a tanh MLP) on the observation and (``n_slots``) the time,
    behind a `RunningInputNorm` if ``normalize``, writing ``"state_value"``."""
    inputs = FlatInput(n_slots, out_key="value_input")
    size = inputs.in_features(observation_size)
    net = MLP(in_features=size, out_features=1, num_cells=list(hidden_sizes), activation_class=nn.Tanh)
    value = normalized_input(net, "value_input", ["state_value"], size if normalize else None, ValueOperator)
    return TensorDictSequential(inputs, value)


def candidate_action(discrete: torch.Tensor, params: torch.Tensor, pick: torch.Tensor):
    """The env's hybrid action ``(device (...), params (..., 3 N))`` of candidate ``pick`` (...)
    among the candidates ``discrete`` (..., K) and ``params`` (..., K, 3 N)."""
    pick = pick[..., None]
    chosen = params.gather(-2, pick[..., None].expand(*pick.shape, params.shape[-1])).squeeze(-2)
    return discrete.gather(-1, pick).squeeze(-1), chosen


class ChosenCandidate(TensorDictModuleBase):
    """Write the env's hybrid action of the chosen candidate."""

    in_keys = [CANDIDATE, ("candidates", "discrete"), ("candidates", "params")]
    out_keys = [DISCRETE, PARAMS]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        candidates = tensordict["candidates", "discrete"], tensordict["candidates", "params"]
        tensordict[DISCRETE], tensordict[PARAMS] = candidate_action(*candidates, tensordict[CANDIDATE])
        return tensordict


def collection_policy(inputs: FlatInput, actor: ProbabilisticActor, layout: HybridActionLayout | None):
    """The whole policy as the env sees it: the input features, the actor, then the masked
    log-probs (hybrid) or the chosen candidate's action (candidates)."""
    tail = ChosenCandidate() if inputs.candidates is not None else MaskedLogProb(actor, layout)
    return TensorDictSequential(inputs, actor, tail)

"""The attention policy over the devices (``algo.network=attention``): one network for any layout
and any number of devices.

Each device, or with Greedy's candidates each candidate action, is one token of features relative
to the UAV (`device_features`, `candidate_features`): nothing in the input is tied to a device's
index or to where the devices lie, so a policy trained on random layouts can run on a layout it
never saw, with another device count. A shared linear embedding, self-attention layers (torch's
``TransformerEncoder``) and a pointer-style head give one logit per token, as in the attention
model of Kool, van Hoof and Welling (ICLR 2019) without its autoregressive decoder (one decision
per slot). The value is read from the mean of the device tokens, each embedded on its own
(`PooledValue`). Permuting the devices permutes the logits (and the parameter blocks) and leaves
the value unchanged; the parameters' shapes do not depend on N.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn

from ..envs.channels import serving_ris, with_height
from ..envs.ris_uav import PARAMS_PER_DEVICE, RISUAVEnv
from ..policies.heuristics import can_upload, upload_time, upload_time_from_own_point

DEVICE_FEATURES = 11  # per device: 2 + 2 offsets, AoI, energy, upload time, ready, slot, 2 UAV position
CANDIDATE_FEATURES = DEVICE_FEATURES + 6  # the scheduled device's, then move (2), charge, kind (3)
STATE_KEYS = ["uav_position", "device_positions", "ris_positions", "aoi", "energy", "slot"]


def device_features(env: RISUAVEnv, state: TensorDictBase, margin: float = 2.0) -> torch.Tensor:
    """Tokens (..., N, 11) of the devices of ``state`` (read from its keys, so a stored transition
    gives its own layout, devices and RISs): offset of the device and of its serving RIS from the UAV / area, AoI / T,
    energy / E_max, Greedy's upload-time estimate from the UAV's position / t_d (`upload_time`,
    capped at 2), whether the device can upload from directly above it, then the slot / T and the
    UAV's position / area (the same on every token)."""
    cfg = env.config
    area = torch.tensor([cfg.x_max, cfg.y_max], device=state.device)
    uav, devices, surfaces = state["uav_position"], state["device_positions"], state["ris_positions"]
    aoi, energy = state["aoi"], state["energy"]
    ris = serving_ris(with_height(devices, 0.0), surfaces[..., None, :, :])[..., :2]
    tau = upload_time(cfg, devices, surfaces, uav[..., None, :], margin)[..., 0, :]
    overhead = upload_time_from_own_point(cfg, devices, surfaces, devices, margin)
    ready = can_upload(cfg, overhead, energy)
    n = devices.shape[-2]
    shared = torch.cat([state["slot"].to(uav.dtype)[..., None] / cfg.n_slots, uav / area], -1)
    parts = [
        (devices - uav[..., None, :]) / area,
        (ris - uav[..., None, :]) / area,
        (aoi / cfg.n_slots)[..., None],
        (energy / cfg.e_max)[..., None],
        (tau / cfg.t_d).clamp_max(2.0)[..., None],
        ready.to(uav.dtype)[..., None],
        shared[..., None, :].expand(*shared.shape[:-1], n, shared.shape[-1]),
    ]
    return torch.cat(parts, -1)


def candidate_features(
    env: RISUAVEnv,
    state: TensorDictBase,
    discrete: torch.Tensor,
    params: torch.Tensor,
    devices: torch.Tensor | None = None,
) -> torch.Tensor:
    """Tokens (..., K, 17) of Greedy's K candidate actions (``discrete`` (..., K), ``params``
    (..., K, 3 N) of `ris_torchrl.policies.GreedyCandidates`): the scheduled device's
    `device_features` (``devices``, computed if not given), then the move it flies / a_max, its
    charging time / t_d and its kind (Greedy's action, a device's, Greedy's with a whole-slot
    charge) one-hot."""
    cfg = env.config
    devices = device_features(env, state) if devices is None else devices
    k, n = discrete.shape[-1], devices.shape[-2]
    scheduled = devices.gather(-2, discrete[..., None].expand(*discrete.shape, devices.shape[-1]))
    blocks = params.unflatten(-1, (n, PARAMS_PER_DEVICE))
    block = blocks.gather(-2, discrete[..., None, None].expand(*discrete.shape, 1, PARAMS_PER_DEVICE)).squeeze(-2)
    move = env.move_of(discrete, state["uav_position"][..., None, :], block[..., :2])
    kind = torch.zeros(k, 3, device=params.device)
    kind[0, 0], kind[1:-1, 1], kind[-1, 2] = 1.0, 1.0, 1.0
    parts = [scheduled, move / cfg.a_max, block[..., 2:] / cfg.t_d, kind.expand(*discrete.shape, 3)]
    return torch.cat(parts, -1)


class Tokens(TensorDictModuleBase):
    """Write the tokens ``out_key`` (..., L, F) of a state: its devices', or (``candidates``, a
    `ris_torchrl.policies.GreedyCandidates`) its candidate actions', which also writes the
    candidates' actions under ``("candidates", "discrete")`` and ``("candidates", "params")``;
    with ``device_key`` also the device tokens there (the value's input, computed once)."""

    def __init__(
        self,
        env: RISUAVEnv,
        candidates: nn.Module | None = None,
        out_key: str = "tokens",
        device_key: str | None = None,
    ):
        super().__init__()
        self.env, self.candidates, self.out_key, self.device_key = env, candidates, out_key, device_key
        self.in_keys = list(STATE_KEYS)
        self.out_keys = [out_key] + ([device_key] if device_key else [])
        if candidates is not None:
            self.out_keys += [("candidates", "discrete"), ("candidates", "params")]

    @property
    def features(self) -> int:
        """F, the size of one token."""
        return DEVICE_FEATURES if self.candidates is None else CANDIDATE_FEATURES

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        devices = device_features(self.env, tensordict)
        if self.device_key:
            tensordict[self.device_key] = devices
        if self.candidates is None:
            tensordict[self.out_key] = devices
            return tensordict
        discrete, params = self.candidates(tensordict)
        tensordict[self.out_key] = candidate_features(self.env, tensordict, discrete, params, devices)
        tensordict["candidates", "discrete"], tensordict["candidates", "params"] = discrete, params
        return tensordict


class TokenEncoder(nn.Module):
    """Tokens (..., L, F) -> (..., L, dim): a linear embedding shared by the tokens, then
    ``layers`` pre-norm self-attention blocks (``heads`` heads, a feed-forward of 2 dim) and a
    final layer norm. Any L; permuting the tokens permutes the output."""

    def __init__(self, features: int, dim: int, heads: int, layers: int):
        super().__init__()
        self.embed = nn.Linear(features, dim)
        block = nn.TransformerEncoderLayer(dim, heads, 2 * dim, dropout=0.0, batch_first=True, norm_first=True)
        self.attention = nn.TransformerEncoder(block, layers, norm=nn.LayerNorm(dim), enable_nested_tensor=False)

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        batch = tokens.shape[:-2]
        flat = self.embed(tokens.reshape(-1, *tokens.shape[-2:]))
        return self.attention(flat).reshape(*batch, *flat.shape[-2:])


class PointerLogits(nn.Module):
    """One logit per token (..., L) from the encoded tokens (the head starts at zero), plus a
    fixed bias ``prior`` on token 0 (Greedy's own action among the candidates): at initialisation
    the candidate policy is Greedy's action with a probability set by the prior."""

    def __init__(self, features: int, dim: int, heads: int, layers: int, prior: float = 0.0):
        super().__init__()
        self.encoder = TokenEncoder(features, dim, heads, layers)
        self.head = nn.Linear(dim, 1)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)
        self.prior = prior

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        logits = self.head(self.encoder(tokens)).squeeze(-1)
        bias = torch.zeros(logits.shape[-1], device=logits.device, dtype=logits.dtype)
        bias[0] = self.prior
        return logits + bias


class DeviceHybridNet(nn.Module):
    """The env's own hybrid action from device tokens: logits (..., N) per device, the Gaussian
    loc (..., 3 N) from a parameter head per device token (initialised small) and a learned
    state-independent scale (3 entries, shared by the devices), expanded to (..., 3 N)."""

    def __init__(self, features: int, dim: int, heads: int, layers: int, init_std: float):
        super().__init__()
        self.encoder = TokenEncoder(features, dim, heads, layers)
        self.logit = nn.Linear(dim, 1)
        self.params = nn.Linear(dim, PARAMS_PER_DEVICE)
        for head in (self.logit, self.params):
            nn.init.orthogonal_(head.weight, gain=0.01)
            nn.init.zeros_(head.bias)
        self.log_std = nn.Parameter(torch.full((PARAMS_PER_DEVICE,), float(torch.tensor(init_std).log())))

    def forward(self, tokens: torch.Tensor):
        encoded = self.encoder(tokens)
        loc = self.params(encoded).flatten(-2)
        scale = self.log_std.exp().repeat(tokens.shape[-2]).expand_as(loc)
        return self.logit(encoded).squeeze(-1), loc, scale


class PooledValue(nn.Module):
    """V(s) (..., 1) from device tokens, without attention (the value needs no per-token
    output, and attention's cost would double the update's): each token through ``layers`` shared
    tanh layers of width ``dim``, their mean, a tanh layer and a linear output (Deep Sets, Zaheer
    et al. 2017). Any number of tokens; permuting them leaves it unchanged."""

    def __init__(self, features: int, dim: int, layers: int = 2):
        super().__init__()
        sizes = [features] + [dim] * layers
        self.tokens = nn.Sequential(*(m for a, b in zip(sizes, sizes[1:]) for m in (nn.Linear(a, b), nn.Tanh())))
        self.out = nn.Sequential(nn.Linear(dim, dim), nn.Tanh(), nn.Linear(dim, 1))

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        return self.out(self.tokens(tokens).mean(-2))

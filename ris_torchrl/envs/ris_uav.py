"""The RIS-assisted UAV charging and data-collection system as a batched TorchRL environment."""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from . import channels, phases
from .config import SystemConfig
from .energy import harvested_power, propulsion_power

PARAMS_PER_DEVICE = 3  # (a_x, a_y, delta)


def device_layout(config: SystemConfig, generator: torch.Generator | None = None, shape=()) -> torch.Tensor:
    """Device positions (*shape, N, 2), m, on ``generator``'s device: ``config.device_positions``,
    or independent layouts drawn as ``config.layout`` says (uniform, clustered, mixed or varied; default
    generator: the fixed layout, seeded by ``config.layout_seed``)."""
    cfg = config
    if generator is None:
        generator = torch.Generator().manual_seed(cfg.layout_seed)
    if cfg.device_positions is not None:
        positions = torch.tensor(cfg.device_positions, dtype=torch.get_default_dtype(), device=generator.device)
        return positions.expand(*shape, cfg.n_devices, 2).clone()
    dev = generator.device
    area = torch.tensor([cfg.x_max, cfg.y_max], device=dev)
    positions = torch.rand(*shape, cfg.n_devices, 2, generator=generator, device=dev) * area
    if cfg.layout == "uniform":
        return positions
    centres = torch.rand(*shape, cfg.clusters, 2, generator=generator, device=dev) * area
    chosen = torch.randint(cfg.clusters, (*shape, cfg.n_devices), generator=generator, device=dev)
    offsets = torch.randn(*shape, cfg.n_devices, 2, generator=generator, device=dev) * cfg.cluster_spread
    clustered = centres.gather(-2, chosen[..., None].expand(*chosen.shape, 2)) + offsets
    clustered = torch.minimum(torch.maximum(clustered, torch.zeros_like(area)), area)
    if cfg.layout == "clustered":
        return clustered
    uniform = torch.rand(*shape, cfg.n_devices, 1, generator=generator, device=dev) < 0.5
    mixed = torch.where(uniform, positions, clustered)
    if cfg.layout == "mixed":
        return mixed
    kind = torch.randint(3, (*shape, 1, 1), generator=generator, device=dev)  # varied: one kind per layout
    return torch.where(kind == 0, positions, torch.where(kind == 1, clustered, mixed))


class RISUAVEnv(EnvBase):
    """A batch of RIS-UAV systems stepped together with tensor operations (docs/system-model.md,
    "Equations as implemented").

    Action: ``("action", "discrete")`` the scheduled IoTD n in [0, N) and ``("action", "params")``
    the N concatenated blocks (a_x [m], a_y [m], delta [s]); block k sits at [3k, 3k + 3) and only
    the scheduled device's block is used; ``config.move_frame`` says how (a_x, a_y) become the
    move (`move_of`). Observation (Eq. 23): UAV position / area, AoI / T,
    energy / E_max, then (``observe_offsets``) each device's offset from the UAV / area. Raw
    ``uav_position`` (m), ``aoi``, ``energy`` (J), ``device_positions`` (N, 2) and
    ``ris_positions`` (R, 3), m (the layout, which changes at resets with ``resample_layout`` and
    ``resample_ris``) and the slot metrics
    ``uav_energy`` (J), ``aoi_mean``, ``uploaded``, ``clipped`` are in every step's output.
    Episodes are truncated after T slots. The env draws all its randomness (fading, AO starts,
    random phases, random starts and layouts) from its own ``generator``, seeded by ``seed``.

    Simulating from a given state (a planner, MCTS): the state lives in the TensorDict, not in
    the env, so ``env.step(state)`` from any ``state`` with the keys ``uav_position``, ``aoi``,
    ``energy``, ``slot`` and an action simulates that slot (``step(...)["next"]``) and changes
    nothing in the env but its generator's stream; `set_layout` places the devices of a copy.

    Args:
        config: the system (every field validated; default `SystemConfig()`, the paper's scenario).
        batch_size: the batch of independent systems stepped at once, e.g. ``(1024,)``; ``()`` for one.
        device: where the state and every step live (``"cpu"``, ``"cuda"``).
        seed: the seed of the env's own generator; None draws a fresh one.
    """

    batch_locked = True

    def __init__(
        self,
        config: SystemConfig | None = None,
        *,
        batch_size: tuple[int, ...] | torch.Size = (),
        device: str | torch.device = "cpu",
        seed: int | None = None,
    ):
        super().__init__(device=device, batch_size=torch.Size(batch_size))
        self.config = config if config is not None else SystemConfig()
        self.generator = torch.Generator(device=self.device)
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)
        cfg = self.config
        self._area = torch.tensor([cfg.x_max, cfg.y_max], device=self.device)
        ris = torch.tensor(cfg.ris_positions, dtype=torch.get_default_dtype(), device=self.device)
        # (R, 3) shared by the batch, or (*batch, R, 3) with resample_ris (drawn at every reset)
        self.ris_positions = ris.expand(*self.batch_size, *ris.shape).clone() if cfg.resample_ris else ris
        self._configured_ris = ris
        self.device_positions = device_layout(cfg).to(self.device).expand(*self.batch_size, cfg.n_devices, 2).clone()
        self._ris_links()
        self._make_specs()

    # --- specs ------------------------------------------------------------------------------
    def _make_specs(self) -> None:
        cfg, shape, dev = self.config, self.batch_size, self.device
        n, r = cfg.n_devices, len(cfg.ris_positions)
        low, high = (bound.to(dev).repeat(n) for bound in self.block_bounds(cfg))
        ris_high = torch.tensor([cfg.x_max, cfg.y_max, max(z for *_, z in cfg.ris_positions)], device=dev)
        self.action_spec = Composite(
            action=Composite(
                discrete=Categorical(n, shape=shape, device=dev),
                params=Bounded(low.expand(*shape, -1), high.expand(*shape, -1), shape=(*shape, 3 * n), device=dev),
                shape=shape,
                device=dev,
            ),
            shape=shape,
            device=dev,
        )
        aoi_high = (cfg.n_slots + 1.0) / cfg.n_slots
        offsets = 2 * n if cfg.observe_offsets else 0
        obs_low = torch.cat([torch.zeros(2 + 2 * n), -torch.ones(offsets)]).to(dev)
        obs_high = torch.cat([torch.ones(2), torch.full((n,), aoi_high), torch.ones(n + offsets)]).to(dev)
        scalar = dict(shape=shape, device=dev)
        self.observation_spec = Composite(
            observation=Bounded(
                obs_low.expand(*shape, -1), obs_high.expand(*shape, -1), shape=(*shape, obs_low.numel()), device=dev
            ),
            uav_position=Bounded(0.0, self._area.expand(*shape, -1), shape=(*shape, 2), device=dev),
            device_positions=Bounded(0.0, self._area.expand(*shape, n, -1), shape=(*shape, n, 2), device=dev),
            ris_positions=Bounded(0.0, ris_high.expand(*shape, r, -1), shape=(*shape, r, 3), device=dev),
            aoi=Bounded(1.0, cfg.n_slots + 1.0, shape=(*shape, n), device=dev),
            energy=Bounded(0.0, cfg.e_max, shape=(*shape, n), device=dev),
            slot=Bounded(0, cfg.n_slots, dtype=torch.int64, **scalar),
            uav_energy=Unbounded(**scalar),
            aoi_mean=Unbounded(**scalar),
            uploaded=Binary(shape=shape, dtype=torch.bool, device=dev),
            clipped=Binary(shape=shape, dtype=torch.bool, device=dev),
            shape=shape,
            device=dev,
        )
        self.reward_spec = Unbounded(shape=(*shape, 1), device=dev)
        flag = lambda: Categorical(2, shape=(*shape, 1), dtype=torch.bool, device=dev)  # noqa: E731
        self.done_spec = Composite(done=flag(), terminated=flag(), truncated=flag(), shape=shape, device=dev)

    @property
    def param_sizes(self) -> tuple[int, ...]:
        """The parameter block sizes (3, ..., 3) of the N devices, for the module factories."""
        return (PARAMS_PER_DEVICE,) * self.config.n_devices

    @staticmethod
    def block_bounds(config: SystemConfig) -> tuple[torch.Tensor, torch.Tensor]:
        """(low, high) of one parameter block (a_x, a_y, delta): moves in [-a_max, a_max], or
        offsets in [-2 a_max, 2 a_max] in the ``toward`` frame (so every move stays reachable)."""
        reach = config.a_max * (2.0 if config.move_frame == "toward" else 1.0)
        return torch.tensor([-reach, -reach, 0.0]), torch.tensor([reach, reach, config.t_d])

    def move_of(self, scheduled: torch.Tensor, position: torch.Tensor, block_move: torch.Tensor) -> torch.Tensor:
        """The move (..., 2), m, that the block's (a_x, a_y) asks for: itself (``absolute``), or in
        the ``toward`` frame the move toward device ``scheduled`` clipped to a_max plus the offset,
        clipped again to a_max per axis."""
        a_max = self.config.a_max
        if self.config.move_frame == "toward":
            toward = (self.position_of(scheduled) - position).clamp(-a_max, a_max)
            block_move = toward + block_move
        return block_move.clamp(-a_max, a_max)

    def block_move_of(self, scheduled: torch.Tensor, position: torch.Tensor, move: torch.Tensor) -> torch.Tensor:
        """Inverse of `move_of` for a move (..., 2) in [-a_max, a_max]^2: the block's (a_x, a_y)."""
        if self.config.move_frame == "toward":
            return move - (self.position_of(scheduled) - position).clamp(-self.config.a_max, self.config.a_max)
        return move

    # --- state ------------------------------------------------------------------------------
    def _set_seed(self, seed: int | None) -> None:
        self.generator.seed() if seed is None else self.generator.manual_seed(seed)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        cfg, shape, dev = self.config, self.batch_size, self.device
        if cfg.resample_layout:
            self.device_positions = self._blend(
                tensordict, device_layout(cfg, self.generator, shape), self.device_positions
            )
        if cfg.resample_ris:
            xy = torch.rand(*self.ris_positions.shape[:-1], 2, generator=self.generator, device=dev) * self._area
            drawn = torch.cat([xy, self.ris_positions[..., 2:]], -1)
            if cfg.resample_ris_share < 1:
                moved = torch.rand(*shape, 1, 1, generator=self.generator, device=dev) < cfg.resample_ris_share
                drawn = torch.where(moved, drawn, self._configured_ris)
            if cfg.one_ris_share > 0:
                one = torch.rand(*shape, 1, 1, generator=self.generator, device=dev) < cfg.one_ris_share
                drawn = torch.where(one, drawn[..., :1, :].expand_as(drawn), drawn)
            self.ris_positions = self._blend(tensordict, drawn, self.ris_positions)
        if cfg.resample_layout or cfg.resample_ris:
            self._ris_links()
        if cfg.random_start:
            start = torch.rand(*shape, 2, generator=self.generator, device=dev) * self._area
        else:
            start = torch.tensor(cfg.uav_start, dtype=torch.get_default_dtype(), device=dev).expand(*shape, 2)
        fresh = TensorDict(
            uav_position=start.clone(),
            aoi=torch.ones(*shape, cfg.n_devices, device=dev),
            energy=torch.full((*shape, cfg.n_devices), cfg.e_init * cfg.e_max, device=dev),
            slot=torch.zeros(shape, dtype=torch.int64, device=dev),
            uav_energy=torch.zeros(shape, device=dev),
            aoi_mean=torch.ones(shape, device=dev),
            uploaded=torch.zeros(shape, dtype=torch.bool, device=dev),
            clipped=torch.zeros(shape, dtype=torch.bool, device=dev),
            batch_size=shape,
            device=dev,
        )
        if tensordict is not None and "_reset" in tensordict.keys() and "uav_position" in tensordict.keys():
            fresh = fresh.apply(lambda new, old: self._blend(tensordict, new, old), tensordict.select(*fresh.keys()))
        fresh["observation"] = self._observe(fresh["uav_position"], fresh["aoi"], fresh["energy"])
        fresh["device_positions"] = self.device_positions.clone()
        fresh["ris_positions"] = self._ris_state()
        fresh["done"] = torch.zeros(*shape, 1, dtype=torch.bool, device=dev)
        fresh["terminated"] = fresh["done"].clone()
        fresh["truncated"] = fresh["done"].clone()
        return fresh

    def _blend(self, tensordict, new, old):
        """``new`` where the batch entry is being reset (``_reset``), ``old`` elsewhere."""
        if tensordict is None or "_reset" not in tensordict.keys():
            return new
        mask = tensordict["_reset"].reshape(self.batch_size)
        return torch.where(mask.view(*mask.shape, *(1,) * (new.dim() - mask.dim())), new, old)

    def _observe(self, position, aoi, energy) -> torch.Tensor:
        """Eq. (23) normalised: position / area, AoI / T, energy / E_max (and the device offsets)."""
        cfg = self.config
        parts = [position / self._area, aoi / cfg.n_slots, energy / cfg.e_max]
        if cfg.observe_offsets:
            parts.append(((self.device_positions - position[..., None, :]) / self._area).flatten(-2))
        return torch.cat(parts, dim=-1)

    # --- dynamics (the slot of docs/system-model.md) --------------------------------------------
    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        cfg, dev = self.config, self.device
        shape, n = self.batch_size, cfg.n_devices
        scheduled = tensordict["action", "discrete"].reshape(shape).long()
        blocks = tensordict["action", "params"].reshape(*shape, n, PARAMS_PER_DEVICE)
        block = blocks.gather(-2, scheduled[..., None, None].expand(*shape, 1, PARAMS_PER_DEVICE)).squeeze(-2)
        delta = block[..., 2].clamp(0.0, cfg.t_d) * cfg.harvesting
        position, aoi, energy = tensordict["uav_position"], tensordict["aoi"], tensordict["energy"]
        move = self.move_of(scheduled, position, block[..., :2])

        # 1. move, clip to the area, propulsion energy of the move flown (Eq. 13)
        target = position + move
        new_position = torch.minimum(target.clamp_min(0.0), self._area)
        clipped = (target != new_position).any(-1)
        speed = torch.linalg.vector_norm(new_position - position, dim=-1) / cfg.t_d
        propulsion = propulsion_power(speed, cfg) * cfg.t_d

        # channels at the new position, one block-fading realisation for the whole slot
        gain = self._gains(new_position, scheduled)  # (..., N)
        sched_mask = torch.nn.functional.one_hot(scheduled, n).bool()
        gain_scheduled = gain.gather(-1, scheduled[..., None]).squeeze(-1)

        # 2.-3. charge all devices (Eq. 8 / Remark 3) into their buffers (Eq. 11)
        harvested = delta[..., None] * harvested_power(cfg.p_u * gain, cfg)
        charging = cfg.p_u * delta  # Eq. (12)
        available = torch.clamp_max(energy + harvested, cfg.e_max)

        # 4. upload of the scheduled device (Eq. 16)
        upload_time = cfg.t_d - delta
        needed = upload_time * cfg.p_d
        paper = cfg.energy_accounting == "paper"
        budget = (energy if paper else available).gather(-1, scheduled[..., None]).squeeze(-1)
        transmits = budget >= needed
        rate = cfg.bandwidth * torch.log2(1.0 + cfg.p_d * gain_scheduled / cfg.sigma2)
        uploaded = transmits & (upload_time * rate >= cfg.z_min) & (upload_time > 0)
        if cfg.energy_accounting == "packet":  # a sent packet ends the transmission
            packet_time = torch.where(rate > 0, cfg.z_min / rate, torch.zeros_like(rate))  # no link: z_min = 0
            needed = torch.where(uploaded, cfg.p_d * torch.minimum(packet_time, upload_time), needed)
        spent = 0.0 if paper else sched_mask * (needed * transmits)[..., None]
        new_energy = (available - spent).clamp_min(0.0)
        new_aoi = torch.where(sched_mask & uploaded[..., None], torch.ones_like(aoi), aoi + 1.0)

        # 5. reward, Eq. (25) with the corrections listed in docs/system-model.md
        uav_energy = propulsion + charging
        if cfg.aoi_reward == "mean":
            aoi_reward = -new_aoi.mean(-1)
        else:
            aoi_reward = (aoi - new_aoi).sum(-1)
        reward = aoi_reward - uav_energy / cfg.omega + cfg.r1 * clipped

        slot = tensordict["slot"] + 1
        truncated = (slot >= cfg.n_slots)[..., None]
        return TensorDict(
            observation=self._observe(new_position, new_aoi, new_energy),
            uav_position=new_position,
            device_positions=self.device_positions.clone(),
            ris_positions=self._ris_state(),
            aoi=new_aoi,
            energy=new_energy,
            slot=slot,
            uav_energy=uav_energy,
            aoi_mean=new_aoi.mean(-1),
            uploaded=uploaded,
            clipped=clipped,
            reward=reward[..., None],
            done=truncated.clone(),
            truncated=truncated,
            terminated=torch.zeros_like(truncated),
            batch_size=shape,
            device=dev,
        )

    def set_layout(self, device_positions: torch.Tensor, ris_positions: torch.Tensor | None = None) -> None:
        """Place the devices at ``device_positions`` ((N, 2) for every env, or (*batch, N, 2)), m,
        and, with ``resample_ris``, the RISs at ``ris_positions`` ((R, 3) or (*batch, R, 3), m),
        and recompute the layout's RIS links: the next steps, from any state, use that layout."""
        self.device_positions = device_positions.expand(*self.batch_size, -1, -1).clone()
        if ris_positions is not None:
            if not self.config.resample_ris:
                raise ValueError("set_layout(ris_positions=...) needs resample_ris=True (else the config's RISs)")
            self.ris_positions = ris_positions.expand(*self.batch_size, -1, -1).clone()
        self._ris_links()

    @property
    def shares_layout(self) -> bool:
        """Whether every env of the batch has the config's devices and RISs (neither resampled)."""
        return not (self.config.resample_layout or self.config.resample_ris)

    def _ris_state(self) -> torch.Tensor:
        """``ris_positions`` of the state, (*batch, R, 3), m."""
        return self.ris_positions.expand(*self.batch_size, *self.ris_positions.shape[-2:]).clone()

    def position_of(self, scheduled: torch.Tensor) -> torch.Tensor:
        """Horizontal position (*batch, *E, 2), m, of the devices indexed by ``scheduled``
        (*batch, *E): the env's batch dimensions, then any others (e.g. candidates)."""
        batch = self.device_positions.shape[:-2]
        flat = scheduled.reshape(*batch, -1)
        index = flat[..., None].expand(*flat.shape, 2)
        return self.device_positions.gather(-2, index).reshape(*scheduled.shape, 2)

    def _ris_links(self) -> None:
        """Cache the parts of the RIS-IoTD links that only depend on the layout (Eq. 4), for every
        RIS: LoS parts (..., R, N, M), scattering scales (..., R, N), and each device's serving RIS
        (..., N) (Remark 1). Recomputed only when the layout changes. With the fixed layout every
        env shares them, cached once without the batch dimensions."""
        positions = self.device_positions
        if self.shares_layout:
            positions = positions.reshape(-1, *positions.shape[-2:])[0]  # (N, 2), the same in every env
        devices = channels.with_height(positions, 0.0)
        surfaces = self.ris_positions.expand(*positions.shape[:-2], *self.ris_positions.shape[-2:])
        ris = surfaces.movedim(-2, 0)  # (R, ..., 3)
        los, scale = channels.ris_device_components(ris, devices.unsqueeze(0), self.config)
        self._ris_los = los.movedim(0, -3)
        self._ris_scale = scale.movedim(0, -2)
        self._serving = channels.serving_ris_index(devices, self.ris_positions[..., None, :, :])

    def _gains(self, position: torch.Tensor, scheduled: torch.Tensor) -> torch.Tensor:
        """Effective gains G_n (..., N) of all devices under the phases chosen for ``scheduled``.

        Only the scheduled device's scattered RIS-IoTD vector g ~ CN(0, I_M) is drawn in full (the
        phases are chosen on it). For every other device n the phases are independent of g_n, so
        sum_m h_UR[m] phi_m g_n[m] ~ CN(0, norm(h_UR)^2) exactly and one draw per device suffices.
        """
        cfg, gen, dev, shape = self.config, self.generator, self.device, self.batch_size
        n, m = cfg.n_devices, cfg.n_elements
        uav = channels.with_height(position, cfg.h_u)
        devices = channels.with_height(self.device_positions, 0.0)
        h_direct = channels.direct_channel(
            channels.distance(uav[..., None, :], devices), channels.complex_normal((*shape, n), gen, dev), cfg
        )
        pick = scheduled[..., None]
        shared = self.shares_layout  # one layout: links (R, N, M), (R, N), serving (N,)
        if shared:
            serving = self._serving[scheduled]  # (...)
            los_scheduled = self._ris_los[serving, scheduled]  # (..., M)
            scale = self._ris_scale[serving]  # (..., N)
        else:
            serving = self._serving.expand(*shape, n).gather(-1, pick).squeeze(-1)  # (...)
            los = self._ris_los.expand(*shape, *self._ris_los.shape[-3:])
            los = los.gather(-3, serving[..., None, None, None].expand(*shape, 1, n, m)).squeeze(-3)  # (..., N, M)
            los_scheduled = los.gather(-2, pick[..., None].expand(*shape, 1, m)).squeeze(-2)
            scale = self._ris_scale.expand(*shape, *self._ris_scale.shape[-2:])
            scale = scale.gather(-2, serving[..., None, None].expand(*shape, 1, n)).squeeze(-2)  # (..., N)
        h_ur = channels.uav_ris_channel(uav, channels.ris_at(self.ris_positions, serving), cfg)  # (..., M)

        h_rd = los_scheduled + scale.gather(-1, pick) * channels.complex_normal((*shape, m), gen, dev)
        cascade = h_rd * h_ur  # c_m = h_RD[m] h_UR[m] of the scheduled device (Eq. 7), (..., M)
        h_direct_scheduled = h_direct.gather(-1, pick).squeeze(-1)
        reflection = phases.configure(cfg.phase, h_direct_scheduled, cascade, cfg.bits, cfg.ao_iters, gen)

        weights = h_ur * reflection  # h_UR[m] phi_m
        if shared and len(cfg.ris_positions) == 1:  # one RIS: one product with its (N, M) links
            reflected_los = weights @ self._ris_los[0].mT
        elif shared:
            reflected_los = (self._ris_los[serving] @ weights[..., :, None]).squeeze(-1)
        else:
            reflected_los = (los @ weights[..., :, None]).squeeze(-1)
        spread = torch.linalg.vector_norm(torch.view_as_real(weights), dim=(-2, -1))[..., None]  # norm(h_UR)
        reflected = reflected_los + scale * spread * channels.complex_normal((*shape, n), gen, dev)
        reflected = reflected.scatter(-1, pick, (cascade * reflection).sum(-1, keepdim=True))
        return (h_direct + reflected).abs().square()

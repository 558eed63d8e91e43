"""Geometry and block-fading channels of the UAV-IoTD and UAV-RIS-IoTD links (Eqs. 1-7).

All functions are batched: leading dimensions broadcast. Distances below 1 m (the
reference distance of alpha_0) are clamped to 1 m so the far-field model stays finite.
"""

from __future__ import annotations

import math

import torch

from .config import SystemConfig

REFERENCE_DISTANCE = 1.0


def distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Euclidean distance over the last dimension, clamped at the 1 m reference distance."""
    return torch.linalg.vector_norm(a - b, dim=-1).clamp_min(REFERENCE_DISTANCE)


def serving_ris_index(point: torch.Tensor, ris_positions: torch.Tensor) -> torch.Tensor:
    """Index (...) of the RIS nearest ``point`` (..., 3): it serves the slot (Remark 1).
    ``ris_positions`` (..., R, 3) broadcasts against ``point``'s leading dimensions: (R, 3) for
    every point, or e.g. (B, 1, R, 3) for points (B, N, 3) of B systems with their own RISs."""
    return distance(point[..., None, :], ris_positions).argmin(-1)


def serving_ris(point: torch.Tensor, ris_positions: torch.Tensor) -> torch.Tensor:
    """Position (..., 3) of the RIS nearest ``point`` (..., 3) (``ris_positions`` as in `serving_ris_index`)."""
    return ris_at(ris_positions, serving_ris_index(point, ris_positions))


def ris_at(ris_positions: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """Position (..., 3) of RIS ``index`` (...) among ``ris_positions`` (..., R, 3), which
    broadcasts against ``index``'s dimensions."""
    ris = ris_positions.expand(*index.shape, *ris_positions.shape[-2:])
    return ris.gather(-2, index[..., None, None].expand(*index.shape, 1, 3)).squeeze(-2)


def with_height(xy: torch.Tensor, height: float) -> torch.Tensor:
    """Append the z coordinate ``height`` to points (..., 2)."""
    return torch.cat([xy, torch.full_like(xy[..., :1], height)], -1)


def complex_normal(shape, generator: torch.Generator | None, device) -> torch.Tensor:
    """Samples of CN(0, 1): independent real and imaginary parts of variance 1/2."""
    parts = torch.randn(*shape, 2, generator=generator, device=device)
    return torch.view_as_complex(parts.mul_(math.sqrt(0.5)))


def steering_vector(direction: torch.Tensor, m_r: int, m_c: int, spacing: float) -> torch.Tensor:
    """UPA response a(u) = a_r(u) kron a_c(u), Eqs. (3) and (5).

    ``direction``: (..., 2) direction cosines (u_x, u_y) = (sin theta cos xi, sin theta sin xi);
    ``spacing`` in wavelengths. Rows run along x, columns along y; element (r, c) sits at
    index r * m_c + c and has phase -2 pi spacing (r u_x + c u_y).
    """
    scale = -2.0 * math.pi * spacing

    def line(count: int, cosine: torch.Tensor) -> torch.Tensor:  # a_r or a_c, (..., count)
        phase = torch.arange(count, device=cosine.device, dtype=cosine.dtype) * (scale * cosine[..., None])
        return torch.polar(torch.ones_like(phase), phase)

    return (line(m_r, direction[..., 0])[..., :, None] * line(m_c, direction[..., 1])[..., None, :]).flatten(-2)


def path_gain(d: torch.Tensor, exponent: float, config: SystemConfig) -> torch.Tensor:
    """Large-scale power gain alpha_0 d^-k."""
    return config.alpha_0 * d.pow(-exponent)


def mean_rate(
    config: SystemConfig, device_positions: torch.Tensor, ris_positions: torch.Tensor, position: torch.Tensor
) -> torch.Tensor:
    """R_n (..., P, N), bit/s, of each device at ``device_positions`` (..., N, 2) to a UAV at each
    of the points ``position`` (..., P, 2) from the mean channel: path loss only, the serving RIS's
    N_ris reflections added in phase with the direct link (no RIS when ``phase="off"``). The
    RISs ``ris_positions`` (R, 3) serve every system, or (..., R, 3) each its own."""
    uav = with_height(position, config.h_u)[..., None, :]
    devices = with_height(device_positions, 0.0)[..., None, :, :]
    amplitude = path_gain(distance(uav, devices), config.k1, config).sqrt()
    if config.phase != "off":
        ris = serving_ris(devices, ris_positions[..., None, None, :, :])
        uav_ris = path_gain(distance(uav, ris), config.k2, config)
        reflected = uav_ris * path_gain(distance(devices, ris), config.k3, config)
        amplitude = amplitude + config.n_elements * reflected.sqrt()
    return config.bandwidth * torch.log2(1.0 + config.p_d * amplitude.square() / config.sigma2)


def direct_channel(d_ud: torch.Tensor, nlos: torch.Tensor, config: SystemConfig) -> torch.Tensor:
    """Rician UAV-IoTD channel h_UD, Eq. (1); ``nlos`` ~ CN(0, 1) of the same shape."""
    r = config.r_ud
    los = torch.polar(torch.ones_like(d_ud), -2.0 * math.pi * d_ud / config.wavelength)
    small_scale = math.sqrt(r / (r + 1.0)) * los + math.sqrt(1.0 / (r + 1.0)) * nlos
    return path_gain(d_ud, config.k1, config).sqrt() * small_scale


def uav_ris_channel(q_uav: torch.Tensor, q_ris: torch.Tensor, config: SystemConfig) -> torch.Tensor:
    """Deterministic LoS UAV-RIS channel h_UR, Eq. (2): shape (..., M)."""
    d = distance(q_uav, q_ris)
    direction = (q_uav - q_ris)[..., :2] / d[..., None]
    a = steering_vector(direction, config.m_r, config.m_c, config.spacing)
    return path_gain(d, config.k2, config).sqrt()[..., None] * a


def ris_device_components(
    q_ris: torch.Tensor, q_devices: torch.Tensor, config: SystemConfig
) -> tuple[torch.Tensor, torch.Tensor]:
    """The two parts of the Rician RIS-IoTD channels, Eq. (4): h_RD = los + scale * g.

    ``q_ris``: (..., 3), broadcast against ``q_devices``: (..., N, 3). Returns the deterministic
    part sqrt(alpha_0 d^-k3 r/(r+1)) a(u_RD), shape (..., N, M), and the scale
    sqrt(alpha_0 d^-k3 /(r+1)) of the scattered part g ~ CN(0, I_M), shape (..., N).
    """
    d = distance(q_devices, q_ris[..., None, :])
    direction = (q_devices - q_ris[..., None, :])[..., :2] / d[..., None]
    amplitude = path_gain(d, config.k3, config).sqrt()
    r = config.r_rd
    los = (amplitude * math.sqrt(r / (r + 1.0)))[..., None] * steering_vector(
        direction, config.m_r, config.m_c, config.spacing
    )
    return los, amplitude * math.sqrt(1.0 / (r + 1.0))


def ris_device_channel(
    q_ris: torch.Tensor, q_devices: torch.Tensor, nlos: torch.Tensor, config: SystemConfig
) -> torch.Tensor:
    """Rician RIS-IoTD channels h_RD, Eq. (4): shape (..., N, M), with ``nlos`` ~ CN(0, I_M)."""
    los, scale = ris_device_components(q_ris, q_devices, config)
    return los + scale[..., None] * nlos


def cascade_coefficients(h_rd: torch.Tensor, h_ur: torch.Tensor) -> torch.Tensor:
    """c_m = h_RD[m] h_UR[m], so h_URD = sum_m c_m e^{j phi_m}, Eq. (7): shape (..., N, M)."""
    return h_rd * h_ur[..., None, :]


def phase_shifts(indices: torch.Tensor, bits: int) -> torch.Tensor:
    """Unit-modulus reflection coefficients e^{j 2 pi l / 2^b} of level indices l."""
    angle = torch.arange(2**bits, device=indices.device, dtype=torch.get_default_dtype()) * (2.0 * math.pi / 2**bits)
    return torch.take(torch.polar(torch.ones_like(angle), angle), indices)


def effective_gain(h_direct: torch.Tensor, cascade: torch.Tensor, reflection: torch.Tensor) -> torch.Tensor:
    """G = |h_UD + sum_m c_m phi_m|^2 for reflection coefficients ``reflection`` (..., M)."""
    return (h_direct + (cascade * reflection).sum(-1)).abs().square()

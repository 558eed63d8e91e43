"""Channels (Eqs. 1-7): mean gains against alpha_0 d^-k and the UPA steering vector."""

import math

import pytest
import torch

from ris_torchrl import SystemConfig
from ris_torchrl.envs import channels

CFG = SystemConfig()
SAMPLES = 200_000


def test_direct_link_mean_gain_is_path_loss():
    d = torch.full((SAMPLES,), 50.0)
    gen = torch.Generator().manual_seed(0)
    h = channels.direct_channel(d, channels.complex_normal((SAMPLES,), gen, "cpu"), CFG)
    expected = 1e-3 * 50.0**-3.5
    assert h.abs().square().mean().item() == pytest.approx(expected, rel=0.02)


def test_uav_ris_link_is_deterministic_los_with_path_loss_per_element():
    uav = torch.tensor([230.0, 160.0, 10.0])
    ris = torch.tensor(CFG.ris_positions[0])
    h = channels.uav_ris_channel(uav, ris, CFG)
    d = torch.linalg.vector_norm(uav - ris).item()
    assert h.shape == (64,)
    assert torch.allclose(h.abs().square(), torch.full((64,), 1e-3 * d**-2.0), rtol=1e-5)


def test_ris_device_link_mean_gain_per_element():
    ris = torch.tensor([200.0, 200.0, 20.0])
    devices = torch.tensor([[[100.0, 250.0, 0.0]]]).expand(SAMPLES // 64, 1, 3)
    gen = torch.Generator().manual_seed(1)
    nlos = channels.complex_normal((SAMPLES // 64, 1, 64), gen, "cpu")
    h = channels.ris_device_channel(ris, devices, nlos, CFG)
    d = math.dist([200, 200, 20], [100, 250, 0])
    assert h.abs().square().mean().item() == pytest.approx(1e-3 * d**-2.2, rel=0.02)


def test_steering_vector_unit_modulus_and_phase_progression():
    u = torch.tensor([0.3, -0.5])
    a = channels.steering_vector(u, 8, 8, 0.5).view(8, 8)
    assert torch.allclose(a.abs(), torch.ones(8, 8))
    along_rows = a[1:, :] / a[:-1, :]
    along_cols = a[:, 1:] / a[:, :-1]
    assert torch.allclose(
        along_rows, torch.polar(torch.tensor(1.0), torch.tensor(-math.pi * 0.3)).expand(7, 8), atol=1e-5
    )
    assert torch.allclose(
        along_cols, torch.polar(torch.tensor(1.0), torch.tensor(math.pi * 0.5)).expand(8, 7), atol=1e-5
    )
    assert a[0, 0].item() == pytest.approx(1.0)


def test_cascade_equals_matrix_form():
    gen = torch.Generator().manual_seed(2)
    h_rd = channels.complex_normal((1, 16), gen, "cpu")
    h_ur = channels.complex_normal((16,), gen, "cpu")
    phi = channels.phase_shifts(torch.randint(4, (16,), generator=gen), 2)
    matrix = h_rd[0] @ torch.diag(phi) @ h_ur
    via_coefficients = (channels.cascade_coefficients(h_rd, h_ur) * phi).sum(-1)[0]
    assert torch.allclose(matrix, via_coefficients, atol=1e-5)


def test_distance_is_clamped_at_reference():
    a = torch.tensor([1.0, 1.0, 0.0])
    assert channels.distance(a, a).item() == 1.0


def test_serving_ris_is_nearest():
    ris = torch.tensor([[0.0, 0.0, 20.0], [400.0, 400.0, 20.0]])
    points = torch.tensor([[10.0, 10.0, 0.0], [390.0, 300.0, 0.0]])
    assert torch.equal(channels.serving_ris(points, ris), ris)


def test_mean_rate_of_greedys_estimate_matches_the_link_budget_by_hand():
    """R_n = B log2(1 + P_D |h|^2 / sigma^2) with |h| = sqrt(alpha_0 d^-k1) plus, with an RIS, its
    64 reflections in phase, sqrt(alpha_0 d_UR^-k2 alpha_0 d_RD^-k3) each (path loss only)."""

    def rate(d_direct, d_ur=None, d_rd=None):
        amplitude = math.sqrt(1e-3 * d_direct**-3.5)
        if d_ur is not None:
            amplitude += 64 * math.sqrt(1e-3 * d_ur**-2.0 * 1e-3 * d_rd**-2.2)
        return 1e6 * math.log2(1 + 1e-6 * amplitude**2 / 1e-13)

    devices = torch.tensor([[100.0, 100.0], [300.0, 60.0]])  # under the UAV, and 204 m away
    uav = torch.tensor([[100.0, 100.0]])
    d_far = math.sqrt(200.0**2 + 40.0**2 + 15.0**2)
    d_ur = math.sqrt(100.0**2 + 100.0**2 + 5.0**2)  # UAV at 15 m to the RIS at (200, 200, 20)
    d_rd = (math.sqrt(100.0**2 + 100.0**2 + 20.0**2), math.sqrt(100.0**2 + 140.0**2 + 20.0**2))
    for phase, expected in (
        ("off", [rate(15.0), rate(d_far)]),
        ("ao", [rate(15.0, d_ur, d_rd[0]), rate(d_far, d_ur, d_rd[1])]),
    ):
        cfg = SystemConfig(n_devices=2, phase=phase)
        ris = torch.tensor(cfg.ris_positions)
        got = channels.mean_rate(cfg, devices.double(), ris.double(), uav.double())[0]
        assert got.tolist() == pytest.approx(expected, rel=1e-9), phase


def test_direct_link_by_hand_for_given_scattering():
    """Eq. (1) at d = 50 m and 120 m with a given scattered part g: h = sqrt(alpha_0 d^-k1)
    (sqrt(r/(r+1)) e^{-j 2 pi d / lambda} + sqrt(1/(r+1)) g), every factor computed here in
    plain Python (the LoS phase and the sign of g both matter for the sum)."""
    cfg = SystemConfig(r_ud=3.0)
    d = torch.tensor([50.0, 120.0], dtype=torch.float64)
    g = torch.tensor([0.3 - 0.8j, -1.1 + 0.2j], dtype=torch.complex128)
    h = channels.direct_channel(d, g, cfg)
    wavelength = 299_792_458.0 / cfg.f_c
    for k, (distance, scattered) in enumerate(zip([50.0, 120.0], [0.3 - 0.8j, -1.1 + 0.2j])):
        phase = -2 * math.pi * distance / wavelength
        los = complex(math.cos(phase), math.sin(phase))
        expected = math.sqrt(cfg.alpha_0 * distance**-cfg.k1) * (math.sqrt(3 / 4) * los + math.sqrt(1 / 4) * scattered)
        assert complex(h[k]) == pytest.approx(expected, rel=1e-9)


def test_uav_ris_link_by_hand_element_by_element():
    """Eq. (2) element by element: h_UR[r M_c + c] = sqrt(alpha_0 d^-k2) e^{-j 2 pi s (r u_x + c u_y)}
    with u the horizontal direction cosines of the UAV seen from the RIS, s the spacing in wavelengths."""
    cfg = SystemConfig(m_r=2, m_c=3)
    uav, ris = (230.0, 160.0, 15.0), tuple(cfg.ris_positions[0])
    h = channels.uav_ris_channel(torch.tensor(uav, dtype=torch.float64), torch.tensor(ris, dtype=torch.float64), cfg)
    d = math.dist(uav, ris)
    u_x, u_y = (uav[0] - ris[0]) / d, (uav[1] - ris[1]) / d
    for r in range(2):
        for c in range(3):
            phase = -2 * math.pi * cfg.spacing * (r * u_x + c * u_y)
            expected = math.sqrt(cfg.alpha_0 * d**-cfg.k2) * complex(math.cos(phase), math.sin(phase))
            assert complex(h[r * 3 + c]) == pytest.approx(expected, rel=1e-9)

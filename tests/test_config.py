"""SystemConfig validation: every bad value raises a ValueError naming the field and the range."""

import pytest

from ris_torchrl import SystemConfig


def test_defaults_are_valid_and_derived_quantities():
    cfg = SystemConfig()
    assert cfg.n_elements == 64
    assert cfg.wavelength == pytest.approx(0.1499, abs=1e-4)
    assert cfg.replace(n_devices=3).n_devices == 3


BAD = [
    ("x_max", 0.0),
    ("y_max", -1.0),
    ("n_devices", 0),
    ("n_devices", 2.5),
    ("n_slots", 0),
    ("t_d", 0.0),
    ("h_u", -5.0),
    ("a_max", 0.0),
    ("m_r", 0),
    ("m_c", -1),
    ("spacing", 0.0),
    ("bits", 0),
    ("bits", 9),
    ("phase", "best"),
    ("ao_iters", 0),
    ("f_c", 0.0),
    ("k1", 0.0),
    ("alpha_0", -1.0),
    ("p_u", 0.0),
    ("p_d", float("nan")),
    ("sigma2", 0.0),
    ("bandwidth", 0.0),
    ("eta", 0.0),
    ("eta", 1.5),
    ("harvest", "quadratic"),
    ("e_max", 0.0),
    ("e_max", -1e-6),
    ("e_init", 1.5),
    ("z_min", -1.0),
    ("energy_accounting", "other"),
    ("aoi_reward", "sum"),
    ("omega", 0.0),
    ("r1", 5.0),
    ("r_ud", -1.0),
    ("uav_start", [500.0, 0.0]),
    ("ris_positions", [[500.0, 200.0, 20.0]]),
    ("ris_positions", []),
    ("ris_positions", [[1.0, 2.0]]),
    ("device_positions", [[0.0, 0.0]]),
    ("layout_seed", -1),
    ("harvest_saturation", 0.0),
]


@pytest.mark.parametrize("field, value", BAD, ids=[f"{f}={v}" for f, v in BAD])
def test_invalid_value_names_field_and_range(field, value):
    with pytest.raises(ValueError, match=rf"SystemConfig\.{field}=.*allowed"):
        SystemConfig(**{field: value})


def test_fixed_phases_need_two_bits():
    with pytest.raises(ValueError, match=r"SystemConfig\.bits=1.*phase='fixed'"):
        SystemConfig(phase="fixed", bits=1)


def test_devices_outside_area_rejected():
    with pytest.raises(ValueError, match=r"device_positions"):
        SystemConfig(n_devices=1, device_positions=[[10.0, 450.0]])

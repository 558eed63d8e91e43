"""Property test: random valid configurations and actions keep every output finite."""

import math
import re

import torch
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.envs.config import AOI_REWARDS, ENERGY_ACCOUNTINGS, HARVEST_MODELS, PHASE_CONTROLLERS, SMALLEST

configs = st.builds(
    lambda area, n, bits, phase, harvest, accounting, reward, h_u, e_max, z_min, k1, n_ris, m, seed: dict(
        x_max=area,
        y_max=area * 0.7,
        n_devices=n,
        bits=max(bits, 2) if phase == "fixed" else bits,
        phase=phase,
        harvest=harvest,
        energy_accounting=accounting,
        aoi_reward=reward,
        h_u=h_u,
        e_max=e_max,
        z_min=z_min,
        k1=k1,
        m_r=m,
        m_c=m,
        n_slots=4,
        layout_seed=seed,
        ris_positions=[[area * (i + 1) / (n_ris + 1), area * 0.35, 20.0] for i in range(n_ris)],
    ),
    st.floats(10.0, 2000.0),
    st.integers(1, 6),
    st.integers(1, 4),
    st.sampled_from(PHASE_CONTROLLERS),
    st.sampled_from(HARVEST_MODELS),
    st.sampled_from(ENERGY_ACCOUNTINGS),
    st.sampled_from(AOI_REWARDS),
    st.floats(SMALLEST, 200.0),
    st.floats(1e-9, 1e-3),
    st.floats(0.0, 1e7),
    st.floats(1.5, 5.0),
    st.integers(1, 3),
    st.integers(1, 4),
    st.integers(0, 1000),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs, st.integers(0, 2**31 - 1), st.floats(-1e3, 1e3, allow_nan=False))
def test_random_configs_and_actions_stay_finite(kwargs, seed, scale):
    env = RISUAVEnv(SystemConfig(**kwargs), batch_size=(3,), seed=seed)
    state = env.reset()
    gen = torch.Generator().manual_seed(seed)
    for _ in range(4):
        n = env.config.n_devices
        state["action", "discrete"] = torch.randint(n, (3,), generator=gen)
        state["action", "params"] = (torch.rand(3, 3 * n, generator=gen) * 2 - 1) * scale
        out = env.step(state)["next"]
        for key in ("observation", "reward", "energy", "aoi", "uav_energy", "uav_position"):
            assert torch.isfinite(out[key].float()).all(), key
        assert (out["energy"] >= 0).all() and (out["energy"] <= env.config.e_max * (1 + 1e-6)).all()
        state = out


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(["x_max", "e_max", "a_max", "bits", "n_devices", "z_min", "eta", "omega"]),
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10)),
)
@example("omega", 8.615349952697496e-259)  # once passed validation and gave a reward of -inf in float32
def test_only_named_value_errors(field, value):
    try:
        cfg = SystemConfig(**{field: value})
    except ValueError as error:  # the field itself, or the one it made inconsistent
        assert re.match(r"SystemConfig\.\w+=.* is invalid: allowed ", str(error))
    else:
        assert not (isinstance(value, float) and math.isnan(value))
        env = RISUAVEnv(cfg, batch_size=(2,), seed=0)
        assert torch.isfinite(env.rollout(2)["next", "reward"]).all()

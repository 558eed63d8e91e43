"""The attention networks over the devices (``algo.network=attention``): permuting the devices
permutes the tokens, the logits and the parameter blocks and leaves the value unchanged; one
trained network runs on 5, 10 and 20 devices, on layouts it never saw."""

from __future__ import annotations

import pytest
import torch
from hydra import compose, initialize_config_module
from tensordict import TensorDict

import ris_torchrl.train
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.hppo import build_hppo, estimate_advantages, policy_factory
from ris_torchrl.modules.attention import (
    DeviceHybridNet,
    PointerLogits,
    PooledValue,
    Tokens,
    candidate_features,
    device_features,
)
from ris_torchrl.policies import GreedyCandidates

N = 6
ris_torchrl.train.register_configs()


def algo(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=["algo=generalist", "trainer=smoke", *overrides]).algo


def randomise(module: torch.nn.Module) -> torch.nn.Module:
    """Every parameter drawn at random: the zero-initialised heads would make any output trivially
    permuted (all zeros)."""
    torch.manual_seed(1)
    with torch.no_grad():
        for parameter in module.parameters():
            parameter.normal_(0.0, 0.5)
    return module


def state_and_permuted(permutation: torch.Tensor):
    """An env of N fixed devices in a mid-episode state, and the same system with the devices in
    the order ``permutation`` (positions, AoI and buffers permuted alike)."""
    generator = torch.Generator().manual_seed(3)
    positions = torch.rand(N, 2, generator=generator) * 400
    config = SystemConfig(n_devices=N, device_positions=positions.tolist())
    env = RISUAVEnv(config, batch_size=(4,), seed=0)
    state = env.reset()
    state["uav_position"] = torch.rand(4, 2, generator=generator) * 400
    state["aoi"] = torch.randperm(4 * N, generator=generator).reshape(4, N).float() + 1  # no ties
    state["energy"] = torch.rand(4, N, generator=generator) * config.e_max
    state["slot"] = torch.tensor([0, 5, 30, 119])
    permuted_env = RISUAVEnv(config.replace(device_positions=positions[permutation].tolist()), batch_size=(4,))
    permuted = state.clone()
    for key in ("aoi", "energy"):
        permuted[key] = state[key][:, permutation]
    permuted["device_positions"] = state["device_positions"][:, permutation]
    return env, state, permuted_env, permuted


PERMUTATION = torch.tensor([3, 0, 5, 1, 4, 2])


def test_device_tokens_logits_blocks_and_value_follow_a_permutation_of_the_devices():
    env, state, permuted_env, permuted = state_and_permuted(PERMUTATION)
    tokens, permuted_tokens = device_features(env, state), device_features(permuted_env, permuted)
    assert tokens.shape == (4, N, 11)
    torch.testing.assert_close(permuted_tokens, tokens[:, PERMUTATION])
    net = randomise(DeviceHybridNet(11, dim=16, heads=2, layers=2, init_std=0.5))
    logits, loc, scale = net(tokens)
    permuted_logits, permuted_loc, _ = net(permuted_tokens)
    torch.testing.assert_close(permuted_logits, logits[:, PERMUTATION], atol=1e-5, rtol=1e-5)
    blocks = loc.unflatten(-1, (N, 3))[:, PERMUTATION].flatten(-2)
    torch.testing.assert_close(permuted_loc, blocks, atol=1e-5, rtol=1e-5)
    assert scale.shape == loc.shape == (4, 3 * N)
    assert logits.std(-1).min() > 1e-3  # the devices get different logits (far above the tolerance)
    value = randomise(PooledValue(11, dim=16))
    torch.testing.assert_close(value(permuted_tokens), value(tokens), atol=1e-5, rtol=1e-5)


def test_candidate_logits_follow_a_permutation_of_the_devices():
    """Candidates 1..N are the devices' (permuted with them); Greedy's two candidates, 0 and
    N + 1, keep their places and their logits."""
    env, state, permuted_env, permuted = state_and_permuted(PERMUTATION)
    discrete, params = GreedyCandidates(env)(state)
    permuted_discrete, permuted_params = GreedyCandidates(permuted_env)(permuted)
    order = torch.cat([torch.tensor([0]), 1 + PERMUTATION, torch.tensor([N + 1])])
    inverse = torch.argsort(PERMUTATION)  # device i of the env is device inverse[i] of the permuted one
    torch.testing.assert_close(permuted_discrete, inverse[discrete[:, order]])
    tokens = candidate_features(env, state, discrete, params)
    permuted_tokens = candidate_features(permuted_env, permuted, permuted_discrete, permuted_params)
    assert tokens.shape == (4, N + 2, 17)
    torch.testing.assert_close(permuted_tokens, tokens[:, order], atol=1e-5, rtol=1e-5)
    net = randomise(PointerLogits(17, dim=16, heads=2, layers=1, prior=2.0))
    logits = net(tokens)
    torch.testing.assert_close(net(permuted_tokens), logits[:, order], atol=1e-5, rtol=1e-5)
    assert logits.std(-1).min() > 1e-3


@pytest.mark.parametrize("action", ["candidates", "hybrid"])
def test_one_network_runs_on_5_10_and_20_devices(action):
    """The parameters of a network built on 10 devices drive whole episodes on 5 and 20 devices
    (new random layouts), with valid actions; a device count changes no parameter shape."""
    config = algo(f"algo.action={action}")
    trained = build_hppo(config, RISUAVEnv(SystemConfig(n_devices=10, resample_layout=True), batch_size=(2,)))
    params = {"actor": TensorDict.from_module(trained.actor).data.clone()}
    make_policy = policy_factory(config)(params)
    for n in (5, 10, 20):
        env = RISUAVEnv(SystemConfig(n_devices=n, n_slots=6, resample_layout=True), batch_size=(3,), seed=n)
        policy = make_policy(env)
        shapes = {k: v.shape for k, v in TensorDict.from_module(build_hppo(config, env).actor).items(True, True)}
        assert shapes == {k: v.shape for k, v in params["actor"].items(True, True)}
        with torch.no_grad():
            rollout = env.rollout(6, policy)
        assert rollout.shape == (3, 6)
        scheduled = rollout["action", "discrete"]
        assert ((scheduled >= 0) & (scheduled < n)).all()
        assert env.action_spec.is_in(rollout[:, 0].select("action"))
        assert torch.isfinite(rollout["next", "reward"]).all()


@pytest.mark.parametrize("steps", [6, 9], ids=["whole episodes", "an episode ends inside"])
@pytest.mark.parametrize("action", ["candidates", "hybrid"])
def test_the_values_tokens_of_a_collected_batch_are_those_of_its_states(action, steps):
    """The collection policy writes the value's device tokens of the states it acts on, and
    `estimate_advantages` those of the next states (the following step's within an episode):
    both equal the tokens computed afresh from each state, also where an episode ends inside
    the batch and the next row starts from a reset. Equal up to float32 rounding: the same
    state in another batch shape can round 1 ulp apart (vectorised and scalar float kernels)."""
    config = algo(f"algo.action={action}", "algo.obs_norm=true")
    env = RISUAVEnv(
        SystemConfig(n_devices=N, n_slots=6, resample_layout=True, resample_ris=True), batch_size=(3,), seed=0
    )
    parts = build_hppo(config, env)
    with torch.no_grad():
        batch = env.rollout(steps, parts.policy, break_when_any_done=False)
    batch["next", "reward"] = batch["next", "reward"] * 0.01
    estimate_advantages(parts, batch)
    afresh = Tokens(env, out_key="fresh")
    for states in (batch, batch["next"]):
        torch.testing.assert_close(states["value_tokens"], afresh(states.clone())["fresh"], rtol=1e-6, atol=0.0)

"""``agents.build_agent`` wires each method's settings into its parts (the config as shipped)."""

import pytest
import torch
from hydra import compose, initialize_config_module
from torchrl.objectives import DQNLoss

import ris_torchrl.train  # noqa: F401  (registers the env config node)
from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.agents import build_agent
from ris_torchrl.modules import MultiPassQNet
from ris_torchrl.objectives import PDDPGLoss, PDQNLoss
from ris_torchrl.replay import make_replay_buffer


def agent_of(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        algo = compose("config", overrides=list(overrides)).algo
    env = RISUAVEnv(SystemConfig(), batch_size=(4,), seed=0)
    return build_agent(algo, env, make_replay_buffer(8, 4, prioritized=algo.prioritized), anneal_frames=100), env, algo


def test_the_default_method_trains_the_charging_times_only_from_its_initial_delta():
    agent, env, algo = agent_of("algo=ipdqn")
    loss = agent.learner.loss
    assert isinstance(loss, PDQNLoss) and loss.inverting_gradients and loss.actor_blocks == "all"
    assert torch.equal(loss.trained_params, torch.tensor([False, False, True]).repeat(10))
    blocks = agent.actor(env.reset())["action", "params"].view(4, 10, 3)
    assert torch.allclose(blocks[..., 2], torch.full((4, 10), algo.initial_delta), atol=1e-3)  # output std 1e-4
    assert torch.allclose(blocks[..., :2], torch.zeros(4, 10, 2), atol=0.1)  # mid-range (of +-40 m): toward the device
    assert agent.exploration.eps.item() == algo.eps_init


@pytest.mark.parametrize(
    ("overrides", "check"),
    [
        (["algo.actor_trains=all"], lambda loss: loss.trained_params is None),
        (["algo.actor_blocks=taken"], lambda loss: loss.actor_blocks == "taken"),
        (["algo.inverting_gradients=false"], lambda loss: not loss.inverting_gradients),
        (["algo=mpdqn"], lambda loss: isinstance(loss.critic_network.module, MultiPassQNet)),
        (["algo=pddpg"], lambda loss: isinstance(loss, PDDPGLoss)),
        (["algo=dqn"], lambda loss: isinstance(loss, DQNLoss)),
    ],
)
def test_each_switch_reaches_the_loss(overrides, check):
    agent, _, _ = agent_of("algo=ipdqn", *overrides)
    assert check(agent.learner.loss)


def test_mid_range_initial_charge_when_initial_delta_is_null():
    agent, env, _ = agent_of("algo=ipdqn", "algo.initial_delta=null")
    blocks = agent.actor(env.reset())["action", "params"].view(4, 10, 3)
    assert torch.allclose(blocks[..., 2], torch.full((4, 10), env.config.t_d / 2), atol=1e-3)

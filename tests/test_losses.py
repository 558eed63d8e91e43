"""PDQNLoss and PDDPGLoss: targets, weights, gradient isolation, target updates, keys."""

import pytest
import torch
from tensordict import TensorDict
from torchrl.objectives import HardUpdate, SoftUpdate

from hybrid_tasks import make_specs, random_transitions
from ris_torchrl.modules import make_pddpg_modules, make_pdqn_modules
from ris_torchrl.objectives import PDDPGLoss, PDQNLoss, invert_gradients

PARAM_SIZES = (1, 2, 1)
SMALL = dict(actor_hidden_sizes=(16,), critic_hidden_sizes=(16,))
SPECS = make_specs(PARAM_SIZES)
AGENTS = ["pdqn", "mpdqn", "pddpg"]


def make_loss(agent, **loss_kwargs):
    if agent == "pddpg":
        modules = make_pddpg_modules(*SPECS, param_sizes=PARAM_SIZES, **SMALL)
        loss = PDDPGLoss(modules.actor, modules.critic, **loss_kwargs)
    else:
        modules = make_pdqn_modules(*SPECS, multipass=agent == "mpdqn", param_sizes=PARAM_SIZES, **SMALL)
        loss = PDQNLoss(modules.actor, modules.critic, **loss_kwargs)
    loss.make_value_estimator(gamma=0.9)
    SoftUpdate(loss, tau=0.5)  # an updater owns the targets (TorchRL warns otherwise)
    return loss, modules


def transitions(agent, n=32):
    data = random_transitions(*SPECS, n, terminated=torch.arange(n).unsqueeze(-1) % 3 == 0)
    data["next", "done"][1] = True  # truncated, not terminated: still bootstraps
    if agent == "pddpg":
        data["action_scores"] = torch.rand(n, 3) * 2 - 1
    return data


def grads(params):
    return [p.grad for p in params.values(True, True)]


def critic_values(loss, params, td):
    with params.to_module(loss.critic_network):
        return loss.critic_network(td.clone())[loss._critic_value_key]


def expected_td_error(agent, loss, data):
    """|Q(s, a) - y| with y = r + gamma (1 - terminated) V'(s') computed by hand."""
    next_td = data["next"].select("observation")
    with loss.target_actor_network_params.to_module(loss.actor_network):
        loss.actor_network(next_td)
    next_q = critic_values(loss, loss.target_critic_network_params, next_td)
    q = critic_values(loss, loss.critic_network_params, data)
    if agent == "pddpg":
        next_value, pred = next_q.squeeze(-1), q.squeeze(-1)
    else:
        next_value = next_q.max(-1).values
        pred = q.gather(-1, data["action", "discrete"].unsqueeze(-1)).squeeze(-1)
    not_terminated = (~data["next", "terminated"]).float().squeeze(-1)
    target = data["next", "reward"].squeeze(-1) + 0.9 * not_terminated * next_value
    return (pred - target).abs()


@pytest.mark.parametrize("agent", AGENTS)
def test_target_and_priority(agent):
    loss, _ = make_loss(agent)
    # make the targets differ from the online networks before checking the target formula
    for param in loss.target_critic_network_params.values(True, True):
        param.data.add_(0.1)
    data = transitions(agent)
    out = loss(data)
    assert set(out.keys()) == {"loss_actor", "loss_value", "pred_value", "target_value", "td_error"}
    assert all(value.shape == () for value in out.values())
    with torch.no_grad():
        expected = expected_td_error(agent, loss, data)
    torch.testing.assert_close(data["td_error"], expected)
    torch.testing.assert_close(out["loss_value"], (expected**2).mean())


@pytest.mark.parametrize("agent", AGENTS)
def test_importance_weights_scale_the_value_loss(agent):
    loss, _ = make_loss(agent)
    data = transitions(agent)
    data["priority_weight"] = torch.rand(32)
    out = loss(data)
    weights = data["priority_weight"]
    expected = (weights * data["td_error"] ** 2).sum() / weights.sum()
    torch.testing.assert_close(out["loss_value"], expected)


@pytest.mark.parametrize("agent", AGENTS)
@pytest.mark.parametrize("inverting_gradients", [False, True])
def test_gradient_isolation(agent, inverting_gradients):
    loss, _ = make_loss(agent, inverting_gradients=inverting_gradients)
    out = loss(transitions(agent))
    out["loss_value"].backward(retain_graph=True)
    assert all(g is None or not g.any() for g in grads(loss.actor_network_params))
    assert any(g is not None and g.any() for g in grads(loss.critic_network_params))
    loss.zero_grad()
    out["loss_actor"].backward()
    assert all(g is None or not g.any() for g in grads(loss.critic_network_params))
    assert any(g is not None and g.any() for g in grads(loss.actor_network_params))


@pytest.mark.parametrize("agent", AGENTS)
def test_actor_loss_is_minus_the_objective(agent):
    for inverting_gradients in (False, True):
        torch.manual_seed(0)
        loss, modules = make_loss(agent, inverting_gradients=inverting_gradients)
        data = transitions(agent)
        with torch.no_grad():
            values = modules.critic(modules.actor(data.select("observation")))
        objective = values["state_action_value" if agent == "pddpg" else "action_value"].sum(-1)
        torch.testing.assert_close(loss(data)["loss_actor"], -objective.mean())


def test_inverting_gradients_scale_the_actor_gradient():
    loss, modules = make_loss("pdqn", inverting_gradients=True)
    data = transitions("pdqn")
    actor = modules.actor.module  # shares its parameters with the loss
    loss(data)["loss_actor"].backward()
    inverted = [p.grad.clone() for p in actor.parameters()]
    # by hand: the ascent direction dJ/dx, inverted at x, pushed through the actor
    actor.zero_grad()
    params = actor(data["observation"])
    leaf = params.detach().requires_grad_()
    objective = modules.critic.module(data["observation"], leaf).sum(-1).mean()
    ascent = torch.autograd.grad(objective, leaf)[0]
    (-(params * invert_gradients(ascent, leaf.detach(), actor.low, actor.high)).sum()).backward()
    for got, param in zip(inverted, actor.parameters()):
        torch.testing.assert_close(got, param.grad)


def test_taken_blocks_move_only_the_stored_actions_block():
    loss, modules = make_loss("pdqn", actor_blocks="taken", param_sizes=PARAM_SIZES)
    data = transitions("pdqn")
    actor = modules.actor.module
    loss(data)["loss_actor"].backward()
    got = [p.grad.clone() for p in actor.parameters()]
    # by hand: the ascent of Q(s, k, x) for the stored k, masked to block k's entries
    actor.zero_grad()
    params = actor(data["observation"])
    leaf = params.detach().requires_grad_()
    k = data["action", "discrete"]
    chosen = modules.critic.module(data["observation"], leaf).gather(-1, k.unsqueeze(-1)).sum()
    ascent = torch.autograd.grad(chosen, leaf)[0]
    owner = torch.tensor([0, 1, 1, 2])
    (-(params * ascent * (owner == k.unsqueeze(-1))).sum() / len(k)).backward()
    for mine, param in zip(got, actor.parameters()):
        torch.testing.assert_close(mine, param.grad)
    assert not torch.equal(got[-1], torch.zeros_like(got[-1]))
    with pytest.raises(ValueError, match="param_sizes"):
        make_loss("pdqn", actor_blocks="taken")
    with pytest.raises(ValueError, match="actor_blocks"):
        make_loss("pdqn", actor_blocks="some")


def test_trained_params_leave_the_other_outputs_alone():
    mask = torch.tensor([True, False, False, True])
    loss, modules = make_loss("pdqn", trained_params=mask, inverting_gradients=True)
    loss(transitions("pdqn"))["loss_actor"].backward()
    output_layer = modules.actor.module.net[-1]
    assert torch.equal(output_layer.weight.grad[~mask], torch.zeros_like(output_layer.weight.grad[~mask]))
    assert (output_layer.weight.grad[mask] != 0).any()


def test_invert_gradients_fades_towards_the_bound():
    low, high = torch.zeros(3), torch.full((3,), 2.0)
    action = torch.tensor([1.8, 1.8, 1.0])
    ascent = torch.tensor([1.0, -1.0, 1.0])
    torch.testing.assert_close(invert_gradients(ascent, action, low, high), torch.tensor([0.1, -0.9, 0.5]))


@pytest.mark.parametrize("updater_class", [SoftUpdate, HardUpdate])
def test_targets_move_only_through_the_updater(updater_class):
    loss, _ = make_loss("mpdqn")
    if updater_class is SoftUpdate:
        updater = SoftUpdate(loss, tau=0.5)
    else:
        updater = HardUpdate(loss, value_network_update_interval=1)
    targets = [loss.target_actor_network_params, loss.target_critic_network_params]
    before = [t.clone() for t in targets]
    optimizer = torch.optim.SGD(loss.parameters(), lr=0.5)
    for _ in range(3):
        out = loss(transitions("mpdqn"))
        optimizer.zero_grad()
        (out["loss_actor"] + out["loss_value"]).backward()
        optimizer.step()
    assert all((t == b).all() for t, b in zip(targets, before))
    for _ in range(2):  # HardUpdate copies on its (interval + 1)-th step
        updater.step()
    assert all(not (t == b).all() for t, b in zip(targets, before))
    if updater_class is HardUpdate:
        assert (loss.target_critic_network_params == loss.critic_network_params.data).all()


def test_set_keys_end_to_end():
    torch.manual_seed(0)
    modules = make_pdqn_modules(*SPECS, param_sizes=PARAM_SIZES, **SMALL)
    default = PDQNLoss(modules.actor, modules.critic)
    renamed_modules = make_pdqn_modules(
        SPECS[0],
        SPECS[1]["action"],
        param_sizes=PARAM_SIZES,
        action_key="act",
        action_value_key="q",
        **SMALL,
    )
    renamed_modules.actor.load_state_dict(modules.actor.state_dict())
    renamed_modules.critic.load_state_dict(modules.critic.state_dict())
    renamed = PDQNLoss(renamed_modules.actor, renamed_modules.critic)
    renamed.set_keys(
        action_discrete=("act", "discrete"),
        action_value="q",
        reward="r",
        done="finished",
        terminated="ended",
        priority="prio",
        priority_weight="w",
    )
    for loss in (default, renamed):
        loss.make_value_estimator(gamma=0.9)
        SoftUpdate(loss, tau=0.5)
    data = transitions("pdqn")
    data["priority_weight"] = torch.rand(32)
    renamed_data = TensorDict(
        {
            "observation": data["observation"],
            "act": data["action"],
            "w": data["priority_weight"],
            "next": {
                "observation": data["next", "observation"],
                "r": data["next", "reward"],
                "finished": data["next", "done"],
                "ended": data["next", "terminated"],
            },
        },
        batch_size=[32],
    )
    out, renamed_out = default(data), renamed(renamed_data)
    for key in ("loss_value", "loss_actor", "target_value"):
        torch.testing.assert_close(renamed_out[key], out[key])
    torch.testing.assert_close(renamed_data["prio"], data["td_error"])
    assert ("act", "discrete") in renamed.in_keys and ("next", "ended") in renamed.in_keys
    with pytest.raises(ValueError, match="not an accepted tensordict key"):
        renamed.set_keys(params="x")


def test_gamma_from_the_value_estimator():
    loss, _ = make_loss("pdqn")
    data = transitions("pdqn")
    loss.make_value_estimator(gamma=0.0)
    target = loss(data)["target_value"]
    torch.testing.assert_close(target, data["next", "reward"].mean())


def test_bad_networks_raise():
    modules = make_pdqn_modules(*SPECS, param_sizes=PARAM_SIZES, **SMALL)
    other = make_pdqn_modules(SPECS[0], SPECS[1]["action"], param_sizes=PARAM_SIZES, action_key="act", **SMALL)
    with pytest.raises(ValueError, match="critic_network must read every actor output"):
        PDQNLoss(modules.actor, other.critic)
    modules.actor.module.__dict__["_buffers"].pop("low")
    with pytest.raises(ValueError, match="inverting_gradients=True needs"):
        PDQNLoss(modules.actor, modules.critic, inverting_gradients=True)

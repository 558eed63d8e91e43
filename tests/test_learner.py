"""Learner: the one learning step (store, gradient updates, targets, PER priorities, beta schedule)."""

import io

import pytest
import torch

from hybrid_tasks import make_specs, random_transitions
from ris_torchrl.learner import Learner
from ris_torchrl.modules import make_pdqn_modules
from ris_torchrl.objectives import PDQNLoss
from ris_torchrl.replay import make_replay_buffer

SPECS = make_specs((2, 2))


def make_learner(prioritized=True, seed=0, **kwargs):
    torch.manual_seed(seed)
    modules = make_pdqn_modules(*SPECS, actor_hidden_sizes=(8,), critic_hidden_sizes=(8,))
    loss = PDQNLoss(modules.actor, modules.critic)
    loss.make_value_estimator(gamma=0.9)
    buffer = make_replay_buffer(
        64, 16, prioritized=prioritized, beta=0.4, generator=torch.Generator().manual_seed(seed)
    )
    options = dict(critic_lr=1e-3, actor_lr=1e-4, tau=0.1) | kwargs
    return Learner.adam(loss, buffer, **options)


def test_store_keeps_the_loss_keys_and_leaves_the_batch_alone():
    learner = make_learner()
    batch = random_transitions(*SPECS, 12).reshape(3, 4)
    batch["aoi_mean"] = torch.zeros(3, 4)  # a key the loss does not read
    shaped = batch["next", "reward"] * 2
    before = batch.clone()
    learner.store(batch, reward=shaped)
    stored = learner.buffer[:]
    assert len(learner.buffer) == 12 and "aoi_mean" not in stored.keys()
    assert set(stored.keys(True, True)) >= {("action", "discrete"), ("action", "params"), ("next", "reward")}
    torch.testing.assert_close(stored["next", "reward"], shaped.reshape(12, 1))
    assert (batch == before).all()


def test_update_steps_both_networks_and_moves_the_targets():
    learner = make_learner(prioritized=False)
    learner.store(random_transitions(*SPECS, 64))
    loss = learner.loss
    actor = loss.actor_network_params.clone()
    critic = loss.critic_network_params.clone()
    target = loss.target_critic_network_params.clone()
    out = learner.update(learner.buffer.sample())
    assert set(out) == {"loss_value", "loss_actor"} and all(isinstance(v, float) for v in out.values())
    for before, after in (
        (actor, loss.actor_network_params),
        (critic, loss.critic_network_params),
        (target, loss.target_critic_network_params),
    ):
        assert any(not torch.equal(before[k], after[k]) for k in before.keys(True, True))


def test_grad_clip_bounds_each_optimizers_gradient_norm():
    learner = make_learner(prioritized=False, grad_clip=1e-3)
    transitions = random_transitions(*SPECS, 64)
    transitions["next", "reward"] = transitions["next", "reward"] * 1e3  # large gradients
    learner.store(transitions)
    learner.update(learner.buffer.sample())
    for optimizer in learner.optimizers:
        grads = [p.grad for group in optimizer.param_groups for p in group["params"] if p.grad is not None]
        assert torch.linalg.vector_norm(torch.stack([g.norm() for g in grads])) <= 1e-3 * (1 + 1e-5)
    with pytest.raises(ValueError, match="grad_clip"):
        make_learner(grad_clip=0.0)


def test_learn_updates_priorities_and_anneals_beta_to_one():
    learner = make_learner(beta_steps=10)
    learner.store(random_transitions(*SPECS, 64))
    tree = learner.buffer.sampler._sum_tree
    before = torch.as_tensor(tree[torch.arange(64)]).clone()
    means = learner.learn(5)
    assert set(means) == {"loss_value", "loss_actor"}
    assert float(learner.buffer.sampler.beta) == pytest.approx(0.4 + 5 * 0.06)
    assert not torch.equal(torch.as_tensor(tree[torch.arange(64)]), before)  # |TD error| priorities
    learner.learn(20)
    assert float(learner.buffer.sampler.beta) == pytest.approx(1.0)
    assert learner.learn(0) == {}


def test_state_dict_round_trip_continues_identically():
    """Through torch.load(weights_only=True), as the checkpoints load."""
    learner = make_learner(beta_steps=50)
    learner.store(random_transitions(*SPECS, 64))
    learner.learn(3)
    stream = io.BytesIO()
    torch.save(learner.state_dict(), stream)
    stream.seek(0)
    state = torch.load(stream, weights_only=True)
    expected = learner.learn(4)  # the original goes on

    fresh = make_learner(beta_steps=50, seed=1)  # other networks, another sampling seed
    fresh.load_state_dict(state)
    assert fresh.learn(4) == expected
    assert float(fresh.buffer.sampler.beta) == pytest.approx(0.4 + 7 * 0.6 / 50)


def test_polyak_targets_move_by_tau_toward_the_networks():
    """Eqs. 36-37: theta' <- tau theta + (1 - tau) theta' for every target parameter, the same
    numbers as TorchRL's per-tensor SoftUpdate."""
    learner = make_learner(prioritized=False, tau=0.1)
    loss = learner.loss
    names = ("actor_network_params", "critic_network_params")
    trained = {name: [k for k, p in getattr(loss, name).items(True, True) if p.requires_grad] for name in names}
    with torch.no_grad():  # move the networks away from their targets
        for name in names:
            for key in trained[name]:
                getattr(loss, name)[key].add_(torch.randn_like(getattr(loss, name)[key]))
    expected = {
        name: {
            k: 0.9 * getattr(loss, f"target_{name}")[k] + 0.1 * getattr(loss, name)[k].detach() for k in trained[name]
        }
        for name in names
    }
    learner.target_updater.step()
    for name in names:
        assert trained[name]
        for key, want in expected[name].items():
            torch.testing.assert_close(getattr(loss, f"target_{name}")[key], want, rtol=1e-6, atol=1e-7)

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


@pytest.mark.parametrize("n", [2, 3])
def test_n_step_store_sums_discounted_rewards_up_to_the_episode_end(n):
    """Episodes of 5 slots, n = 2 and 3, gamma 0.9: reward r_t + 0.9 r_t+1 (+ 0.81 r_t+2; fewer
    terms at the end), next observation n slots on (the last one at the end), and a TD target
    discounted by gamma^k with k the slots spanned."""
    learner = make_learner(prioritized=False, n_steps=n)
    batch = random_transitions(*SPECS, 10).reshape(2, 5)
    obs = torch.arange(10.0).reshape(2, 5, 1).expand_as(batch["observation"])
    batch["observation"], batch["next", "observation"] = obs, obs + 1
    batch["next", "done"][:, -1] = True
    reward = batch["next", "reward"].squeeze(-1)
    learner.store(batch)
    stored = learner.buffer[:]
    spans = torch.tensor([min(n, 5 - t) for t in range(5)]).repeat(2)
    expected = torch.stack([sum(0.9**i * reward[:, t + i] for i in range(n) if t + i < 5) for t in range(5)], -1)
    torch.testing.assert_close(stored["next", "reward"].squeeze(-1), expected.reshape(10))
    torch.testing.assert_close(stored["steps_to_next_obs"].squeeze(-1), spans)
    torch.testing.assert_close(stored["next", "observation"][:, 0], stored["observation"][:, 0] + spans)
    out = learner.loss(stored)
    stored["steps_to_next_obs"] = torch.ones_like(stored["steps_to_next_obs"])
    one_step = learner.loss(stored)
    assert not torch.allclose(out["target_value"], one_step["target_value"])  # gamma^k, not gamma
    with pytest.raises(ValueError, match="n_steps=0 is invalid"):
        make_learner(n_steps=0)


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


def test_the_step_moves_each_parameter_by_lr_times_its_clipped_gradient():
    """With plain SGD, an update changes each critic parameter by -lr x the gradient after
    clipping (clipping comes before the step; after it, the step would use the raw gradient)."""
    reference = make_learner(prioritized=False)
    lr, clip = 10.0, 1e-3
    critic = [p for p in reference.loss.critic_network_params.values(True, True) if p.requires_grad]
    learner = Learner(reference.loss, [torch.optim.SGD(critic, lr=lr)], reference.buffer, tau=0.1, grad_clip=clip)
    transitions = random_transitions(*SPECS, 64)
    transitions["next", "reward"] = transitions["next", "reward"] * 1e3  # gradients far above the clip
    learner.store(transitions)
    batch = learner.buffer.sample()
    losses = learner.loss(batch.clone())
    grads = torch.autograd.grad(losses["loss_value"], critic)
    norm = torch.linalg.vector_norm(torch.stack([g.norm() for g in grads]))
    assert norm > 100 * clip
    before = [p.detach().clone() for p in critic]
    learner.update(batch)
    for old, new, grad in zip(before, critic, grads):
        torch.testing.assert_close(new.detach() - old, -lr * grad * clip / norm, rtol=1e-3, atol=1e-7)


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


def test_learn_reports_the_mean_loss_of_its_updates(monkeypatch):
    """``learn(k)``: k updates on fresh samples, each loss averaged over them (what metrics.csv logs)."""
    learner = make_learner(prioritized=False)
    learner.store(random_transitions(*SPECS, 64))
    losses = iter(
        [
            {"loss_value": 1.0, "loss_actor": -2.0},
            {"loss_value": 2.0, "loss_actor": 0.0},
            {"loss_value": 6.0, "loss_actor": -1.0},
        ]
    )
    monkeypatch.setattr(learner, "update", lambda batch: next(losses))
    assert learner.learn(3) == {"loss_value": 3.0, "loss_actor": -1.0}
    assert learner.learn(0) == {}


def test_the_actor_descends_its_own_loss():
    """With plain SGD on both networks, the actor's parameters move by -lr x the gradient of
    ``loss_actor`` alone (the value loss does not reach them), the critic's by -lr x that of
    ``loss_value`` alone."""
    reference = make_learner(prioritized=False)
    lr = 0.5
    params = {
        name: [p for p in getattr(reference.loss, f"{name}_network_params").values(True, True) if p.requires_grad]
        for name in ("actor", "critic")
    }
    sgd = [torch.optim.SGD(params["actor"], lr=lr), torch.optim.SGD(params["critic"], lr=lr)]
    learner = Learner(reference.loss, sgd, reference.buffer, tau=0.1)
    learner.store(random_transitions(*SPECS, 64))
    batch = learner.buffer.sample()
    losses = learner.loss(batch.clone())
    grads = {
        "actor": torch.autograd.grad(losses["loss_actor"], params["actor"], retain_graph=True),
        "critic": torch.autograd.grad(losses["loss_value"], params["critic"]),
    }
    before = {name: [p.detach().clone() for p in group] for name, group in params.items()}
    learner.update(batch)
    for name in params:
        for old, new, grad in zip(before[name], params[name], grads[name]):
            torch.testing.assert_close(new.detach() - old, -lr * grad, rtol=1e-4, atol=1e-7)


def test_adam_without_an_actor_rate_trains_the_critic_only():
    """``Learner.adam`` with no ``actor_lr``: one optimiser, the critic's; the actor stays put."""
    learner = make_learner(prioritized=False, actor_lr=None)
    assert len(learner.optimizers) == 1
    actor = learner.loss.actor_network_params.clone()
    learner.store(random_transitions(*SPECS, 64))
    learner.learn(2)
    assert (learner.loss.actor_network_params == actor).all()


def test_beta_reaches_one_after_a_single_scheduled_update():
    learner = make_learner(beta_steps=1)
    learner.store(random_transitions(*SPECS, 64))
    learner.learn(1)
    assert float(learner.buffer.sampler.beta) == pytest.approx(1.0)

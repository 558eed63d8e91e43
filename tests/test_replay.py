"""Replay buffers: PER through TorchRL, priorities from the loss (beta annealing: test_learner)."""

import pytest
import torch
from torchrl.data import TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer
from torchrl.objectives import SoftUpdate

from hybrid_tasks import make_specs, random_transitions
from ris_torchrl.modules import make_pdqn_modules
from ris_torchrl.objectives import PDQNLoss
from ris_torchrl.replay import make_replay_buffer

SPECS = make_specs((2, 2))


def test_buffer_kinds_and_sampled_keys():
    uniform = make_replay_buffer(50, 8, prioritized=False)
    assert type(uniform) is TensorDictReplayBuffer
    buffer = make_replay_buffer(50, 8, alpha=0.7, beta=0.5)
    assert isinstance(buffer, TensorDictPrioritizedReplayBuffer)
    buffer.extend(random_transitions(*SPECS, 20))
    batch = buffer.sample()
    assert batch.shape == (8,) and "index" in batch.keys() and "priority_weight" in batch.keys()


@pytest.mark.parametrize("kwargs", [dict(capacity=0), dict(alpha=-1.0), dict(beta=2.0), dict(eps=0.0)])
def test_bad_arguments_raise(kwargs):
    with pytest.raises(ValueError):
        make_replay_buffer(**({"capacity": 10, "batch_size": 4} | kwargs))


def test_loss_updates_priorities_to_td_error_plus_eps():
    torch.manual_seed(0)
    alpha, eps = 0.6, 1e-3
    buffer = make_replay_buffer(64, 16, alpha=alpha, eps=eps)
    buffer.extend(random_transitions(*SPECS, 64))
    modules = make_pdqn_modules(*SPECS, actor_hidden_sizes=(8,), critic_hidden_sizes=(8,))
    loss = PDQNLoss(modules.actor, modules.critic)
    SoftUpdate(loss, tau=0.1)
    batch = buffer.sample()
    index = batch["index"]
    before = torch.as_tensor(buffer.sampler._sum_tree[index])  # the sampler's p^alpha
    loss(batch)
    buffer.update_tensordict_priority(batch)
    after = torch.as_tensor(buffer.sampler._sum_tree[index])
    assert not torch.allclose(after, before)
    expected = (batch["td_error"].double() + eps) ** alpha
    torch.testing.assert_close(after.double(), expected, rtol=1e-5, atol=1e-6)


def test_high_priority_transitions_are_sampled_more():
    buffer = make_replay_buffer(10, 2000, alpha=1.0)
    buffer.extend(random_transitions(*SPECS, 10))
    buffer.update_priority(torch.arange(10), torch.tensor([9.0] + [1.0] * 9))
    counts = torch.bincount(buffer.sample()["index"], minlength=10) / 2000
    assert counts[0] == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize("prioritized", [False, True])
def test_seeded_generator_makes_sampling_reproducible(prioritized):
    data = random_transitions(*SPECS, 40)
    samples = []
    for _ in range(2):
        buffer = make_replay_buffer(40, 16, prioritized=prioritized, generator=torch.Generator().manual_seed(1))
        buffer.extend(data)
        samples.append(buffer.sample()["index"])
    assert torch.equal(*samples)


@pytest.mark.parametrize("capacity", [8, 12])
def test_buffer_state_restores_rows_and_priorities_into_the_same_or_a_larger_buffer(capacity, tmp_path):
    """A buffer's state through a weights-only checkpoint into a buffer of the same or a larger
    capacity: the stored rows, their priorities and the length come back, and the next rows are
    written after the stored ones."""
    from ris_torchrl.replay import buffer_state_dict, load_buffer_state_dict

    buffer = make_replay_buffer(8, 4, alpha=0.7)
    buffer.extend(random_transitions(*SPECS, 6))
    buffer.update_priority(torch.arange(6), torch.arange(1.0, 7.0))
    torch.save(buffer_state_dict(buffer), tmp_path / "buffer.pt")
    restored = make_replay_buffer(capacity, 4, alpha=0.7)
    load_buffer_state_dict(restored, torch.load(tmp_path / "buffer.pt", weights_only=True))
    assert len(restored) == 6 and restored.storage.max_size == capacity
    assert (restored[:6] == buffer[:6]).all()
    leaves = buffer_state_dict(restored)["_sampler"]["_sum_tree"]
    assert leaves.shape == (capacity,)
    assert torch.allclose(leaves[:6], torch.arange(1.0, 7.0) ** 0.7) and (leaves[6:] == 0).all()
    index = restored.extend(random_transitions(*SPECS, 1))
    assert index.tolist() == [6]

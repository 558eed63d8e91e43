"""Phase controllers: the exact optimum against brute force, AO against the optimum and bound."""

import itertools

import numpy as np
import pytest
import torch

from ris_torchrl.envs import phases
from ris_torchrl.envs.channels import complex_normal, phase_shifts

ROUNDING_LOSS = {1: 0.405, 2: 0.811, 3: 0.950}


def amplitude(h0, c, levels, bits):
    return (h0 + (c * phase_shifts(levels, bits)).sum(-1)).abs()


def draw(batch, m, seed, direct_scale=0.5):
    gen = torch.Generator().manual_seed(seed)
    return complex_normal((batch,), gen, "cpu") * direct_scale, complex_normal((batch, m), gen, "cpu")


@pytest.mark.parametrize("bits, m", [(1, 6), (2, 5), (3, 4)])
def test_optimal_equals_brute_force(bits, m):
    h0, c = draw(300, m, seed=bits)
    every = torch.tensor(list(itertools.product(range(2**bits), repeat=m)))
    brute = amplitude(h0[:, None], c[:, None, :], every, bits).max(-1).values
    best = amplitude(h0, c, phases.optimal_phases(h0, c, bits), bits)
    assert torch.allclose(best, brute, rtol=1e-5)


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_ao_below_optimal_below_bound(bits):
    h0, c = draw(256, 64, seed=10 + bits)
    gen = torch.Generator().manual_seed(0)
    ao = amplitude(h0, c, phases.ao_phases(h0, c, bits, 5, gen), bits)
    opt = amplitude(h0, c, phases.optimal_phases(h0, c, bits), bits)
    bound = phases.continuous_bound(h0, c)
    assert torch.all(ao <= opt * (1 + 1e-5))
    assert torch.all(opt <= bound * (1 + 1e-5))
    assert ao.mean() > 0.9 * opt.mean()


def ao_reference(h0, c, start, bits, iters):
    """Algorithm 3 as printed, one receiver and one element at a time in NumPy complex128: each
    element takes the level of largest amplitude (all 2^b tried), until a sweep changes nothing."""
    units = np.exp(2j * np.pi * np.arange(2**bits) / 2**bits)
    result = start.copy()
    for r in range(len(h0)):
        levels = result[r]
        for _ in range(iters):
            changed = False
            for m in range(len(levels)):
                rest = h0[r] + (c[r] * units[levels]).sum() - c[r, m] * units[levels[m]]
                best = int(np.abs(rest + c[r, m] * units).argmax())
                changed |= best != levels[m]
                levels[m] = best
            if not changed:
                break
    return result


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_ao_equals_the_element_by_element_ascent(bits):
    """The fast schedule (fixed points leave, NumPy sweeps on the CPU) gives Algorithm 3's levels."""
    h0, c = draw(48, 32, seed=30 + bits)
    ao = phases.ao_phases(h0, c, bits, 5, torch.Generator().manual_seed(bits))
    start = torch.randint(2**bits, c.shape, generator=torch.Generator().manual_seed(bits)).numpy()
    reference = ao_reference(h0.numpy().astype(complex), c.numpy().astype(complex), start, bits, 5)
    assert np.array_equal(ao.numpy(), reference)


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_ao_ascent_same_on_tensors_and_numpy(bits):
    """The ascent runs on torch tensors off the CPU (e.g. CUDA): same levels as on NumPy arrays."""
    h0, c = draw(64, 32, seed=40 + bits)
    start = torch.randint(2**bits, c.shape, generator=torch.Generator().manual_seed(bits))
    arrays = [h0, c.T.contiguous(), start.T.contiguous(), phase_shifts(torch.arange(2**bits), bits)]
    on_tensors = phases._ascent(torch, *[a.clone() for a in arrays], 5)
    on_numpy = phases._ascent(np, *[a.numpy().copy() for a in arrays], 5)
    assert np.array_equal(on_tensors.numpy(), on_numpy)


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_optimal_beats_the_rounding_loss_on_average(bits):
    h0 = torch.zeros(512, dtype=torch.complex64)
    _, c = draw(512, 64, seed=20 + bits)
    opt = amplitude(h0, c, phases.optimal_phases(h0, c, bits), bits)
    ratio = (opt.square() / phases.continuous_bound(h0, c).square()).mean().item()
    assert ratio > ROUNDING_LOSS[bits]
    assert ratio < 1.0


def test_controllers_are_batched_over_leading_dimensions():
    gen = torch.Generator().manual_seed(3)
    h0 = complex_normal((3, 4), gen, "cpu")
    c = complex_normal((3, 4, 16), gen, "cpu")
    for levels in (
        phases.optimal_phases(h0, c, 2),
        phases.ao_phases(h0, c, 2, 3, gen),
        phases.random_phases(c, 2, gen),
        phases.fixed_phases(c, 2),
    ):
        assert levels.shape == (3, 4, 16) and levels.dtype == torch.long
        assert levels.min() >= 0 and levels.max() < 4
    flat = phases.optimal_phases(h0.reshape(12), c.reshape(12, 16), 2)
    assert torch.equal(flat.view(3, 4, 16), phases.optimal_phases(h0, c, 2))


def test_configure_in_chunks_equals_one_call():
    """Batches above phases.CHUNK_ROWS run in chunks: the same coefficients as one call, in order."""
    h0, c = draw(2 * phases.CHUNK_ROWS + 7, 16, seed=5)
    whole = phase_shifts(phases.optimal_phases(h0, c, 2), 2)
    assert torch.equal(phases.configure("optimal", h0, c, 2, 5, None), whole)
    chunked = phases.configure("optimal", h0.view(-1, 1), c.view(-1, 1, 16), 2, 5, None)
    assert torch.equal(chunked.view(-1, 16), whole)


def test_fixed_is_pi_over_two_and_needs_two_bits():
    c = torch.ones(2, 8, dtype=torch.complex64)
    assert torch.allclose(
        phase_shifts(phases.fixed_phases(c, 3), 3), torch.full((2, 8), 1j, dtype=torch.complex64), atol=1e-6
    )
    with pytest.raises(ValueError, match="bits"):
        phases.fixed_phases(c, 1)


def test_off_turns_the_ris_off_and_unknown_is_rejected():
    h0, c = draw(4, 8, seed=4)
    assert torch.count_nonzero(phases.configure("off", h0, c, 2, 5, None)) == 0
    with pytest.raises(ValueError, match="phase"):
        phases.configure("best", h0, c, 2, 5, None)


def test_random_controller_reproducible_from_generator():
    c = torch.ones(5, 16, dtype=torch.complex64)
    a = phases.random_phases(c, 2, torch.Generator().manual_seed(7))
    b = phases.random_phases(c, 2, torch.Generator().manual_seed(7))
    assert torch.equal(a, b)
    assert len(a.unique()) == 4

"""RIS phase controllers (docs/system-model.md, "RIS phase controllers"), batched over any leading dimensions.

Each maximises |h0 + sum_m c_m e^{j phi_m}| over phi_m in {0, 2 pi / 2^b, ..., 2 pi (2^b - 1) / 2^b}
for one receiver, with h0 = h_UD (shape ``(...)``) and c_m = h_RD[m] h_UR[m] (shape ``(..., M)``).
They return the level indices l_m (phi_m = 2 pi l_m / 2^b), shape ``(..., M)``, dtype long.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from .channels import phase_shifts


def _levels(bits: int, device) -> torch.Tensor:
    return phase_shifts(torch.arange(2**bits, device=device), bits)


def ao_phases(
    h_direct: torch.Tensor,
    cascade: torch.Tensor,
    bits: int,
    iters: int = 5,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """AO-RIS, the paper's Algorithm 3: element-wise coordinate ascent from a random start.

    Each sweep visits the elements in order and gives each the best of its 2^b levels with the
    others fixed; stops after ``iters`` sweeps or when a sweep changes no element anywhere.
    With the rest r of the sum fixed, abs(r + c_m e^{j phi})^2 = abs(r)^2 + abs(c_m)^2 + 2 Re(conj(r) c_m e^{j phi}),
    so the best level is the one nearest arg(r) - arg(c_m). Cost O(iters M).

    A receiver whose sweep changed nothing is at a fixed point and leaves the ascent (same
    result, fewer steps). The sweeps are sequential over the elements, so their cost is the
    per-operation overhead: on the CPU they run on NumPy views of the tensors (a third of
    torch's overhead per operation, benchmarks/ao_ris.py), elsewhere on the tensors.
    """
    m = cascade.shape[-1]
    start = torch.randint(2**bits, cascade.shape, generator=generator, device=cascade.device)
    # element-major layout (M, receivers): each element's step reads contiguous rows
    arrays = [h_direct.reshape(-1), cascade.reshape(-1, m).T.contiguous(), start.reshape(-1, m).T.contiguous()]
    arrays.append(_levels(bits, cascade.device))
    xp = np if cascade.device.type == "cpu" else torch
    if xp is np:
        arrays = [array.detach().numpy() for array in arrays]
    levels = _ascent(xp, *arrays, iters)
    return torch.as_tensor(levels, device=cascade.device).T.reshape(cascade.shape)


def _ascent(xp, direct, coefficients, result, unit, iters: int):
    """The sweeps of `ao_phases` on (M, receivers) arrays of library ``xp`` (numpy or torch):
    the start levels ``result`` are overwritten with the final ones and returned."""
    n_levels = len(unit)
    # the best level is round(arg(rest) / step - arg(c_m) / step) mod 2^b; with the shift below it
    # is the integer part of arg(rest) / step + shift_m, whose argument is positive
    shift = n_levels + 0.5 - xp.angle(coefficients) * (n_levels / (2.0 * math.pi))
    levels = result
    chosen = coefficients * unit[levels]  # c_m e^{j phi_m}
    total = direct + chosen.sum(0)
    active = xp.arange(levels.shape[1])  # receivers not yet at a fixed point, where they sit in result
    for _ in range(iters):
        new, chosen, total = _sweep(xp, chosen, total, coefficients, shift, unit)
        changed = (new != levels).any(0)
        if bool(changed.all()):
            levels = new
            continue
        result[:, active] = new  # a receiver that changed nothing is at a fixed point: it leaves
        active, levels, chosen, total = active[changed], new[:, changed], chosen[:, changed], total[changed]
        coefficients, shift = coefficients[:, changed], shift[:, changed]
        if not len(active):
            break
    result[:, active] = levels
    return result


def _sweep(xp, chosen, total, coefficients, shift, unit):
    """One sweep over the elements in order for every receiver of the (M, receivers) arrays
    (``xp``: numpy or torch, the arrays' library): the new levels, terms c_m e^{j phi_m} and sums."""
    parts, new, n_levels = list(chosen), [], len(unit)
    for k in range(len(parts)):
        rest = total - parts[k]
        best = xp.asarray(xp.angle(rest) * (n_levels / (2.0 * math.pi)) + shift[k], dtype=xp.int64) & (n_levels - 1)
        new.append(best)
        parts[k] = coefficients[k] * unit[best]
        total = rest + parts[k]
    return xp.stack(new), xp.stack(parts), total


def optimal_phases(h_direct: torch.Tensor, cascade: torch.Tensor, bits: int) -> torch.Tensor:
    """Exact discrete optimum by sweeping the M 2^b breakpoints in order (Sanchez et al. 2021).

    For a direction psi of the total, element m takes the level nearest psi - arg(c_m); as psi
    sweeps [0, 2 pi) that choice steps up by one level at M 2^b breakpoints, and the optimum is
    the best of the configurations between consecutive breakpoints, visited with a running sum.
    Element m's breakpoints are phi_m + j 2 pi / 2^b (j = 0, ..., 2^b - 1) with phi_m in
    [0, 2 pi / 2^b), so sorting the M offsets phi_m orders all of them.

    Crossing element m's j-th breakpoint adds a_m u_j d to the total (a_m = c_m e^{j phi_m} at
    psi = 0, u_j = e^{j 2 pi j / 2^b}, d = u_1 - 1), so after the first i elements (in order) of
    round j the total is P_j + d u_j C_i, with C_i the running sum of the sorted a_m and
    P_j = total(psi = 0) + d A (u_0 + ... + u_{j-1}), A = sum_m a_m: one running sum over M, and
    the squared amplitudes of all M 2^b configurations from real products.
    Cost O(M log M + M 2^b), vectorised over the batch.
    """
    n_levels, m = 2**bits, cascade.shape[-1]
    step = 2.0 * math.pi / n_levels
    theta = torch.angle(cascade)  # (..., M)
    start = torch.round(theta / -step).long().bitwise_and_(n_levels - 1)  # levels at psi = 0
    unit = _levels(bits, cascade.device)
    aligned = cascade * torch.take(unit, start)  # a_m
    order = _argsort(torch.remainder(theta + 0.5 * step, step))
    rank = torch.empty_like(order).scatter_(-1, order, torch.arange(m, device=order.device).expand_as(order))
    running = aligned.gather(-1, order).cumsum(-1)  # C_i, (..., M)
    d = unit[1 % n_levels] - unit[0]
    before = torch.cat([unit.new_zeros(1), unit.cumsum(0)[:-1]])  # u_0 + ... + u_{j-1}, (L,)
    rounds = (h_direct + running[..., -1])[..., None] + d * running[..., -1:] * before  # P_j, (..., L)
    # |P_j + d u_j C_i|^2 = |P_j|^2 + |d|^2 |C_i|^2 + 2 Re(conj(P_j) d u_j C_i): the (L, M) table of
    # squared amplitudes as one batched product of (L, 4) and (4, M) factors
    cross = rounds.conj() * (d * unit)  # (..., L)
    ones = torch.ones_like(rounds.real)
    rows = torch.stack([rounds.abs().square(), ones, 2 * cross.real, -2 * cross.imag], -1)  # (..., L, 4)
    power = d.abs().square() * running.abs().square()
    columns = torch.stack([torch.ones_like(power), power, running.real, running.imag], -2)  # (..., 4, M)
    squared = (rows @ columns).flatten(-2)
    best = squared.max(-1, keepdim=True).indices  # index of the last breakpoint crossed
    crossed = (torch.div(best - rank, m, rounding_mode="floor") + 1).clamp(0, n_levels)
    return (start + crossed).bitwise_and_(n_levels - 1)


def _argsort(values: torch.Tensor) -> torch.Tensor:
    """Indices sorting the last dimension; on the CPU through NumPy (torch's CPU sort of short
    rows is several times slower here, profiled in benchmarks/README.md)."""
    if values.device.type == "cpu":
        return torch.from_numpy(np.argsort(values.detach().numpy(), axis=-1))
    return values.argsort(-1)


def fixed_phases(cascade: torch.Tensor, bits: int) -> torch.Tensor:
    """Every phase pi/2 (the paper's Fixed baseline); needs b >= 2."""
    if bits < 2:
        raise ValueError(f"bits={bits} is invalid for the fixed controller: allowed bits >= 2 (pi/2 in the set)")
    return torch.full(cascade.shape, 2**bits // 4, dtype=torch.long, device=cascade.device)


def random_phases(cascade: torch.Tensor, bits: int, generator: torch.Generator | None = None) -> torch.Tensor:
    """Each phase uniform over the 2^b levels (the paper's Random baseline)."""
    return torch.randint(2**bits, cascade.shape, generator=generator, device=cascade.device)


def continuous_bound(h_direct: torch.Tensor, cascade: torch.Tensor) -> torch.Tensor:
    """Amplitude |h0| + sum_m |c_m| of continuous phase alignment: an upper bound on every controller."""
    return h_direct.abs() + cascade.abs().sum(-1)


# Receivers per controller call: larger batches run in chunks of this many, whose working set
# stays in the cache (batch 4096 no slower per env than 1024: benchmarks/README.md).
CHUNK_ROWS = 1024


def configure(
    controller: str,
    h_direct: torch.Tensor,
    cascade: torch.Tensor,
    bits: int,
    iters: int,
    generator: torch.Generator | None,
) -> torch.Tensor:
    """Reflection coefficients (..., M) chosen by the named controller; zeros for ``off`` (no RIS)."""
    if controller == "off":
        return torch.zeros_like(cascade)
    controllers = {
        "ao": lambda h0, c: ao_phases(h0, c, bits, iters, generator),
        "optimal": lambda h0, c: optimal_phases(h0, c, bits),
        "fixed": lambda h0, c: fixed_phases(c, bits),
        "random": lambda h0, c: random_phases(c, bits, generator),
    }
    if controller not in controllers:
        raise ValueError(f"phase={controller!r} is invalid: allowed ao, optimal, fixed, random, off")
    choose = controllers[controller]
    rows = zip(h_direct.reshape(-1).split(CHUNK_ROWS), cascade.reshape(-1, cascade.shape[-1]).split(CHUNK_ROWS))
    levels = torch.cat([choose(h0, c) for h0, c in rows]).reshape(cascade.shape)
    return phase_shifts(levels, bits)

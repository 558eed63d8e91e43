"""RIS phase controllers (docs/system-model.md, "RIS phase controllers"), batched over any leading dimensions.

Each maximises |h0 + sum_m c_m e^{j phi_m}| over phi_m in {0, 2 pi / 2^b, ..., 2 pi (2^b - 1) / 2^b}
for one receiver, with h0 = h_UD (shape ``(...)``) and c_m = h_RD[m] h_UR[m] (shape ``(..., M)``).
They return the level indices l_m (phi_m = 2 pi l_m / 2^b), shape ``(..., M)``, dtype long.
"""

from __future__ import annotations

import math

import torch

from .channels import phase_shifts


def _levels(bits: int, device) -> torch.Tensor:
    return phase_shifts(torch.arange(2**bits, device=device), bits)


# A later AO-RIS sweep over at most this many (row, element) pairs evaluates every element at once;
# above it the element-by-element pass is cheaper (benchmarks/ao_ris.py).
AT_ONCE_ELEMENTS = 4096


def ao_phases(
    h_direct: torch.Tensor,
    cascade: torch.Tensor,
    bits: int,
    iters: int = 5,
    generator: torch.Generator | None = None,
    at_once_elements: int = AT_ONCE_ELEMENTS,
) -> torch.Tensor:
    """AO-RIS, the paper's Algorithm 3: element-wise coordinate ascent from a random start.

    Each sweep visits the elements in order and gives each the best of its 2^b levels with the
    others fixed; stops after ``iters`` sweeps or when a sweep changes no element anywhere.
    With the rest r of the sum fixed, abs(r + c_m e^{j phi})^2 = abs(r)^2 + abs(c_m)^2 + 2 Re(conj(r) c_m e^{j phi}),
    so the best level is the one nearest arg(r) - arg(c_m). Cost O(iters M).

    Same result, fewer steps: a receiver whose sweep changed nothing is at a fixed point and
    leaves the ascent. After the first sweep few elements change, so a later sweep over few
    receivers evaluates all elements against the current sum at once and applies the first one
    that changes (the elements before it keep their levels, so the sum they saw is the same),
    then goes on after it: one step per change instead of one per element. A later sweep runs
    that way while its receivers times M is at most ``at_once_elements`` (0: never).
    """
    n_levels, m = 2**bits, cascade.shape[-1]
    step = 2.0 * math.pi / n_levels
    start = torch.randint(n_levels, cascade.shape, generator=generator, device=cascade.device)
    # element-major layout (M, receivers): each element's step reads contiguous rows
    levels = start.reshape(-1, m).T.contiguous()
    coefficients = cascade.reshape(-1, m).T.contiguous()
    offsets = torch.angle(coefficients) / step
    unit = _levels(bits, cascade.device)
    chosen = coefficients * unit[levels]  # c_m e^{j phi_m}
    total = h_direct.reshape(-1) + chosen.sum(0)
    ascent = (levels, chosen, total, coefficients, offsets, unit)
    moving = torch.arange(levels.shape[1], device=cascade.device)  # receivers not yet at a fixed point
    for sweep in range(iters):
        if not moving.numel():
            break
        at_once = sweep > 0 and moving.numel() * m <= at_once_elements
        moving = (_sweep_at_once if at_once else _sweep_in_order)(moving, *ascent)
    return levels.T.reshape(cascade.shape)


def _best_levels(rest, offsets, n_levels: int) -> torch.Tensor:
    """The level nearest arg(rest) - arg(c_m), for each element of ``offsets`` = arg(c_m) / step
    (modulo 2^b as a bit mask: exact for negative integers in two's complement)."""
    return (
        torch.round(torch.angle(rest).mul_(n_levels / (2.0 * math.pi)).sub_(offsets)).long().bitwise_and_(n_levels - 1)
    )


def _sweep_in_order(rows, levels, chosen, total, coefficients, offsets, unit) -> torch.Tensor:
    """One sweep of the receivers ``rows``, element after element, in place; returns those that changed."""
    everything = rows.numel() == levels.shape[1]
    pick = (lambda x: x) if everything else (lambda x: x[:, rows])
    row_total = total if everything else total[rows]
    row_levels, row_coefficients, row_offsets = pick(levels), pick(coefficients), pick(offsets)
    parts, new = list(pick(chosen)), []
    for k in range(levels.shape[0]):
        rest = row_total - parts[k]
        best = _best_levels(rest, row_offsets[k], unit.numel())
        new.append(best)
        parts[k] = row_coefficients[k] * unit[best]
        row_total = rest + parts[k]
    new = torch.stack(new)
    changed = (new != row_levels).any(0)
    levels[:, rows], chosen[:, rows], total[rows] = new, torch.stack(parts), row_total
    return rows[changed]


def _sweep_at_once(rows, levels, chosen, total, coefficients, offsets, unit) -> torch.Tensor:
    """One sweep of the receivers ``rows``: every element's best level against the current sum at
    once, the first change after each receiver's position applied, until none changes; in place."""
    m = levels.shape[0]
    row_levels, row_chosen, row_total = levels[:, rows], chosen[:, rows], total[rows]
    row_coefficients, row_offsets = coefficients[:, rows], offsets[:, rows]
    elements = torch.arange(m, device=levels.device)[:, None]
    position = torch.zeros_like(rows)
    changed = torch.zeros_like(rows, dtype=torch.bool)
    while True:
        rest = row_total - row_chosen  # (M, rows)
        best = _best_levels(rest, row_offsets, unit.numel())
        differs = (best != row_levels) & (elements >= position)
        has = differs.any(0)
        if not has.any():
            break
        first = differs.int().argmax(0, keepdim=True)  # (1, rows): the first element that changes
        level = torch.where(has, best.gather(0, first), row_levels.gather(0, first))
        part = row_coefficients.gather(0, first) * unit[level]
        row_levels.scatter_(0, first, level)
        row_chosen.scatter_(0, first, part)
        row_total = torch.where(has, (rest.gather(0, first) + part).squeeze(0), row_total)
        position = torch.where(has, first.squeeze(0) + 1, m)
        changed |= has
    levels[:, rows], chosen[:, rows], total[rows] = row_levels, row_chosen, row_total
    return rows[changed]


def optimal_phases(h_direct: torch.Tensor, cascade: torch.Tensor, bits: int) -> torch.Tensor:
    """Exact discrete optimum by sweeping the M 2^b breakpoints in order (Sanchez et al. 2021).

    For a direction psi of the total, element m takes the level nearest psi - arg(c_m); as psi
    sweeps [0, 2 pi) that choice steps up by one level at M 2^b breakpoints, and the optimum is
    the best of the configurations between consecutive breakpoints, visited with a running sum.
    Element m's breakpoints are phi_m + j 2 pi / 2^b (j = 0, ..., 2^b - 1) with phi_m in
    [0, 2 pi / 2^b), so sorting the M offsets phi_m orders all of them.
    Cost O(M log M + M 2^b), vectorised over the batch.
    """
    n_levels, m = 2**bits, cascade.shape[-1]
    step = 2.0 * math.pi / n_levels
    theta = torch.angle(cascade)  # (..., M)
    start = torch.round(-theta / step).long() % n_levels  # levels at psi = 0
    unit = _levels(bits, cascade.device)
    aligned = cascade * unit[start]  # c_m e^{i phi_m} at psi = 0
    total0 = h_direct + aligned.sum(-1)

    offset = torch.remainder(theta + 0.5 * step, step)  # first breakpoint of each element
    order = offset.argsort(-1)
    rank = torch.empty_like(order).scatter_(
        -1, order, torch.arange(m, device=order.device).expand_as(order).contiguous()
    )
    # crossing j moves element m from level start + j to start + j + 1, which adds
    # c_m e^{i (start + j) step} (e^{i step} - 1) = aligned_m turn_j to the total
    turn = unit[:, None] * (unit[1 % n_levels] - unit[0])  # (L, 1)
    deltas = aligned.gather(-1, order)[..., None, :] * turn  # (..., L, M): block j, elements in order
    sums = total0[..., None] + deltas.flatten(-2).cumsum(-1)
    best = sums.abs().argmax(-1, keepdim=True)  # index of the last breakpoint crossed
    crossed = (torch.div(best - rank, m, rounding_mode="floor") + 1).clamp(0, n_levels)
    return (start + crossed) % n_levels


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
    if controller == "ao":
        levels = ao_phases(h_direct, cascade, bits, iters, generator)
    elif controller == "optimal":
        levels = optimal_phases(h_direct, cascade, bits)
    elif controller == "fixed":
        levels = fixed_phases(cascade, bits)
    elif controller == "random":
        levels = random_phases(cascade, bits, generator)
    else:
        raise ValueError(f"phase={controller!r} is invalid: allowed ao, optimal, fixed, random, off")
    return phase_shifts(levels, bits)

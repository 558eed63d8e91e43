"""Hybrid PPO's learning step on one generation's episodes: GAE advantages (`estimate_advantages`),
the epochs of clipped-surrogate minibatch steps (`ppo_update`) and the input norms' running
statistics (`update_input_norms`)."""

from __future__ import annotations

import torch
from tensordict import TensorDict
from torchrl.objectives import ClipPPOLoss

from ..modules.attention import Tokens
from ..modules.ppo import input_norms
from .models import HybridPPOAgent


def estimate_advantages(agent: HybridPPOAgent, batch: TensorDict) -> None:
    """GAE: write ``"advantage"`` and ``"value_target"`` into ``batch`` (envs x steps), first
    the value's tokens of its next states (``agent.value_inputs``, if any, `next_state_tokens`)."""
    with torch.no_grad():
        if agent.value_inputs is not None:
            next_state_tokens(agent.value_inputs, batch)
        agent.loss.value_estimator(batch)


def next_state_tokens(tokens: Tokens, batch: TensorDict) -> None:
    """Write the tokens of ``batch``'s next states (and of its states, unless the collection
    policy wrote them): within an episode the next state of step t is the state of step t + 1,
    so only the last step's are computed when no episode ends before the last step."""
    key = tokens.out_key
    if key not in batch.keys():
        tokens(batch)
    if batch.ndim == 2 and not batch["next", "done"][:, :-1].any():
        last = tokens(batch["next"][:, -1:].select(*tokens.in_keys))[key]
        batch["next", key] = torch.cat([batch[key][:, 1:], last], 1)
    else:
        tokens(batch["next"])


def update_input_norms(agent: HybridPPOAgent, batch: TensorDict) -> None:
    """``algo.obs_norm``: add a generation's policy and value inputs (flat inputs or tokens, one
    statistic per feature) to their norms' running statistics, after the update (so the stored
    log-probs stay those of the policy being trained)."""
    norms = input_norms(agent.actor) + input_norms(agent.value)
    states = batch.select(*agent.value.in_keys, *agent.actor.in_keys, strict=False)
    for norm in norms:
        key = norm.in_keys[0]
        if key not in states.keys():  # the MLP value's flat input, built inside the value
            agent.value.select_subsequence(out_keys=[key])(states)
        norm.update(states[key])


def ppo_update(loss: ClipPPOLoss, optimizer, data, algo, generator: torch.Generator) -> dict:
    """The update step of hybrid PPO on one generation's transitions (advantages already in
    ``data``): ``algo.epochs`` passes of shuffled minibatches, each one step of the summed
    clipped-surrogate, value and entropy losses with the gradient norm clipped to
    ``algo.grad_clip``. Returns the losses, entropy, KL estimate and clip fraction averaged over the steps."""
    logs = []
    for _ in range(algo.epochs):
        for index in torch.randperm(data.shape[0], generator=generator).split(algo.minibatch_size):
            out = loss(data[index])
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            optimizer.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(loss.parameters(), algo.grad_clip)
            optimizer.step()
            logs.append(out.select("loss_objective", "loss_critic", "entropy", "kl_approx", "clip_fraction").detach())
    return {key: torch.stack([log[key] for log in logs]).mean().item() for key in logs[0].keys()}

"""The one learning step of the off-policy learners (P-DQN, MP-DQN, P-DDPG, DQN): store
transitions, then gradient steps of a TorchRL loss from a replay buffer (Eqs. 31-37).
``ris-train``, the tutorials, the tests and the benchmarks all learn through `Learner`; hybrid
PPO's step is `ris_torchrl.hppo.ppo_update`."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import ReplayBuffer
from torchrl.data.postprocs import MultiStep
from torchrl.data.replay_buffers.samplers import PrioritizedSampler
from torchrl.data.replay_buffers.scheduler import LinearScheduler
from torchrl.objectives import LossModule, SoftUpdate

from .replay import buffer_state_dict, load_buffer_state_dict

# TorchRL's DQNLoss names its value loss "loss"; the hybrid losses "loss_value" and "loss_actor".
VALUE_LOSS_NAMES = ("loss_value", "loss")


class Learner:
    """Gradient steps of ``loss`` on batches of ``buffer``.

    `store` keeps the keys the loss reads (``loss.in_keys``); with ``n_steps`` > 1 it stores
    n-step transitions (TorchRL's ``MultiStep``: the discounted sum of the next n rewards and the
    observation n slots later, fewer at the episode's end; the loss's TD(0) target then discounts
    by gamma^n through ``steps_to_next_obs``). `update` takes one step: every
    optimiser steps on the sum of the losses (each loss moves only its own network, Eqs. 34-35),
    each optimiser's gradient norm clipped to ``grad_clip``, then the Polyak targets (Eqs. 36-37).
    With a prioritised buffer, `learn` also writes the new priorities (Eq. 31) and moves beta one
    step along a linear schedule to 1 over ``beta_steps`` updates (Eq. 33; TorchRL's
    ``LinearScheduler``).

    Args:
        loss: a TorchRL ``LossModule`` with a value estimator.
        optimizers: one per trained network (see `Learner.adam`).
        buffer: the replay buffer (``ris_torchrl.replay.make_replay_buffer``).
        tau: Polyak rate of the target networks.
        grad_clip: largest gradient norm per optimiser (None: no clipping).
        beta_steps: updates over which beta reaches 1 (None: beta stays as built).
        n_steps: transitions span this many slots (1: the one-step transitions of Eq. 34).

    Examples:
        >>> learner = Learner.adam(loss, buffer, critic_lr=1e-3, actor_lr=1e-4, tau=0.01, grad_clip=10.0)
        >>> learner.store(rollout)
        >>> losses = learner.learn(updates=100)  # {"loss_value": ..., "loss_actor": ...}, means
    """

    def __init__(
        self,
        loss: LossModule,
        optimizers: list[torch.optim.Optimizer],
        buffer: ReplayBuffer,
        *,
        tau: float,
        grad_clip: float | None = None,
        beta_steps: int | None = None,
        n_steps: int = 1,
    ):
        if grad_clip is not None and not grad_clip > 0:
            raise ValueError(f"grad_clip={grad_clip} is invalid: allowed > 0 or None")
        if not (isinstance(n_steps, int) and n_steps >= 1):
            raise ValueError(f"n_steps={n_steps!r} is invalid: allowed an integer >= 1")
        self.loss, self.optimizers, self.buffer, self.grad_clip = loss, list(optimizers), buffer, grad_clip
        # the n-step sums discount as the loss's value estimator does
        self.multi_step = MultiStep(float(loss.value_estimator.gamma), n_steps) if n_steps > 1 else None
        self.target_updater = SoftUpdate(loss, tau=tau)  # TorchRL's: one lerp_ per network's TensorDict
        self.prioritized = isinstance(buffer.sampler, PrioritizedSampler)
        self.beta_schedule = None
        if self.prioritized and beta_steps is not None:
            # a tensor beta: the schedule's state then loads with torch.load(weights_only=True)
            buffer.sampler.beta = torch.as_tensor(float(buffer.sampler.beta))
            self.beta_schedule = LinearScheduler(buffer, "beta", final_value=1.0, num_steps=max(beta_steps, 1))

    @classmethod
    def adam(
        cls, loss: LossModule, buffer: ReplayBuffer, *, critic_lr: float, actor_lr: float | None = None, **kwargs
    ) -> Learner:
        """A learner with one fused Adam optimiser per network (one kernel per step, half the
        time of ``foreach`` on this CPU): the critic (or DQN's value network) at
        ``critic_lr`` and, when the loss has an actor and ``actor_lr`` is given, the actor."""
        value_params = getattr(loss, "critic_network_params", None)
        if value_params is None:
            value_params = loss.value_network_params
        optimizers = [torch.optim.Adam(value_params.values(True, True), lr=critic_lr, fused=True)]
        actor_params = getattr(loss, "actor_network_params", None)
        if actor_params is not None and actor_lr is not None:
            optimizers.insert(0, torch.optim.Adam(actor_params.values(True, True), lr=actor_lr, fused=True))
        return cls(loss, optimizers, buffer, **kwargs)

    def store(self, batch: TensorDictBase, reward: torch.Tensor | None = None) -> None:
        """Add every transition of ``batch`` to the buffer, with the keys the loss reads;
        ``reward`` (same shape as ``batch["next", "reward"]``) replaces the reward the learner
        sees (e.g. shaped or scaled), ``batch`` itself is left unchanged. Any batch shape; with
        ``n_steps`` > 1 the last dimension is time, in order (e.g. a collector's (envs, T) batch)."""
        transitions = batch.select(*self.loss.in_keys, strict=False)
        if reward is not None:
            transitions["next", "reward"] = reward
        if self.multi_step is not None:
            transitions = self.multi_step(transitions).select(*self.loss.in_keys, "steps_to_next_obs", strict=False)
        # detached: a rollout taken with gradients enabled would tie the storage to the actor's graph
        self.buffer.extend(transitions.detach().reshape(-1))

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """One gradient step on ``batch`` (see the class docstring); the loss values as floats
        (``loss_value``, and ``loss_actor`` for a loss with an actor)."""
        losses = self.loss(batch)
        value = next(losses[name] for name in VALUE_LOSS_NAMES if name in losses.keys())
        actor = losses.get("loss_actor", None)
        for optimizer in self.optimizers:
            optimizer.zero_grad()
        (value if actor is None else value + actor).backward()
        for optimizer in self.optimizers:
            if self.grad_clip is not None:
                params = [p for group in optimizer.param_groups for p in group["params"]]
                torch.nn.utils.clip_grad_norm_(params, self.grad_clip, foreach=True)
            optimizer.step()
        self.target_updater.step()
        return {"loss_value": value.item()} | ({} if actor is None else {"loss_actor": actor.item()})

    def learn(self, updates: int) -> dict[str, float]:
        """``updates`` steps on fresh batches of the buffer; the mean of each loss (empty for 0)."""
        history = []
        for _ in range(updates):
            batch = self.buffer.sample()
            history.append(self.update(batch))
            if self.prioritized:
                self.buffer.update_tensordict_priority(batch)
                if self.beta_schedule is not None:
                    self.beta_schedule.step()
        return {name: sum(row[name] for row in history) / len(history) for name in history[0]} if history else {}

    def state_dict(self) -> dict:
        """Networks and targets, optimisers, buffer contents and priorities, beta schedule."""
        return {
            "loss": self.loss.state_dict(),
            "optimizers": [opt.state_dict() for opt in self.optimizers],
            "buffer": buffer_state_dict(self.buffer),
            "beta_schedule": None if self.beta_schedule is None else self.beta_schedule.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore a `state_dict`."""
        self.loss.load_state_dict(state["loss"])
        for optimizer, saved in zip(self.optimizers, state["optimizers"], strict=True):
            optimizer.load_state_dict(saved)
        load_buffer_state_dict(self.buffer, state["buffer"])
        if self.beta_schedule is not None:
            self.beta_schedule.load_state_dict(state["beta_schedule"])

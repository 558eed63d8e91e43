"""Hybrid PPO as a `ris_torchrl.method.LearningMethod` (``algo=hppo``), one generation top to
bottom: ``trainer.envs`` whole episodes of the stochastic policy from a TorchRL ``Collector``
(`HybridPPOMethod.collect`), then the learning reward, GAE, ``algo.epochs`` passes of minibatch
``ClipPPOLoss`` steps and the input norms (`HybridPPOMethod.update`)."""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase

from ..collectors import episodes_collector
from ..envs import RISUAVEnv
from ..method import LearningMethod
from ..modules.hybrid_distribution import BLOCK
from ..modules.ppo import collection_policy
from ..objectives import learning_reward
from ..rules import check
from .models import attention_inputs, build_hppo, load_returned_networks, policy_factory
from .settings import HybridPPOSettings
from .update import estimate_advantages, ppo_update, update_input_norms


class HybridPPOMethod(LearningMethod):
    """Hybrid PPO: the stochastic policy's episodes (phase ``algo.train_phase``), GAE, then
    `ppo_update`; the learning rate annealed linearly to zero over the budget."""

    settings = HybridPPOSettings

    @classmethod
    def check_config(cls, algo, system) -> None:
        """The checks across settings: the attention heads divide the embedding; a device-count
        range needs the network and the action that any count fits, and layouts drawn per episode."""
        dim = algo.embed_dim
        check("algo.heads", algo.heads, (lambda heads: dim % heads == 0, f"a divisor of algo.embed_dim={dim}"))
        fits = algo.network == "attention" and algo.action == "candidates"
        allowed = "null unless algo.network=attention and algo.action=candidates"
        check("algo.train_devices", algo.train_devices, (lambda counts: counts is None or fits, allowed))
        if algo.train_devices is not None and not system.resample_layout:
            raise ValueError(
                f"algo.train_devices={list(algo.train_devices)} needs env.resample_layout=true (a layout per count)"
            )

    @classmethod
    def runs_on_any_device_count(cls, algo) -> bool:
        """The attention network runs on any device count; the MLP's sizes are fixed by it."""
        return algo.network == "attention"

    policy_factory = staticmethod(policy_factory)

    def __init__(self, algo, trainer, system, seed: int, device="cpu"):
        super().__init__(algo, trainer, system, seed, device)
        self.training = system.replace(random_start=trainer.exploring_starts, phase=algo.train_phase or system.phase)
        self.env = RISUAVEnv(self.training, batch_size=(trainer.envs,), device=device, seed=seed)
        self.agent = build_hppo(algo, self.env)
        if algo.init_from:  # fine-tuning: start from a trained run's returned networks
            load_returned_networks(self.agent, algo.init_from)
        self.collector = episodes_collector(self.env, self.agent.policy)
        self.optimizer = torch.optim.Adam(self.agent.loss.parameters(), lr=algo.lr, eps=1e-5)
        self.schedule = torch.optim.lr_scheduler.LambdaLR(
            self.optimizer, lambda step: 1 - step / trainer.generations if algo.anneal_lr else 1.0
        )
        self.generator = torch.Generator().manual_seed(seed)  # minibatch order
        self.batches = None  # the collector's iterator, started by the first generation (after a resume)
        self.devices = self.training.n_devices  # the device count of the last collected episodes
        counts = range(algo.train_devices[0], algo.train_devices[1] + 1) if algo.train_devices else ()
        self.drawn = {n: iter(self.collector_on(n)) for n in counts}  # algo.train_devices: count -> batches

    def current(self) -> dict:
        actor, value = TensorDict.from_module(self.agent.actor).data, TensorDict.from_module(self.agent.value).data
        return {"actor": actor.clone(), "critic": value.clone()}

    def state_dict(self) -> dict:
        agent = {
            "loss": self.agent.loss.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "schedule": self.schedule.state_dict(),
            "minibatch_generator": self.generator.get_state(),
        }
        return {"agent": agent, "env_generator": self.env.generator.get_state()}

    def load_state_dict(self, state: dict) -> None:
        agent = state["agent"]
        self.agent.loss.load_state_dict(agent["loss"])
        self.optimizer.load_state_dict(agent["optimizer"])
        self.schedule.load_state_dict(agent["schedule"])
        self.generator.set_state(agent["minibatch_generator"])
        self.env.generator.set_state(state["env_generator"])

    def parameters(self):
        return self.agent.loss.parameters()

    def collect(self) -> TensorDictBase:
        """``trainer.envs`` whole episodes of the stochastic policy (on a drawn device count with
        ``algo.train_devices``)."""
        if self.algo.train_devices is not None:
            return self.collect_with_drawn_device_count()
        if self.batches is None:
            self.batches = iter(self.collector)
        return next(self.batches)

    def collector_on(self, devices: int):
        """The episodes of the same actor on ``devices`` devices (``algo.train_devices``): a
        collection policy and a ``Collector`` of an env of that count sharing the training env's
        generator. All are built with the method, so that each generation draws the same from
        the generator in a run and in its resumed copy."""
        env = RISUAVEnv(self.training.replace(n_devices=devices), batch_size=self.env.batch_size, device=self.device)
        env.generator = self.env.generator
        return episodes_collector(env, collection_policy(attention_inputs(env, "candidates"), self.agent.actor, None))

    def collect_with_drawn_device_count(self) -> TensorDictBase:
        """``algo.train_devices``: a generation's episodes on a device count drawn uniformly from
        the range (from the training env's generator), by that count's collector."""
        low, high = self.algo.train_devices
        self.devices = int(torch.randint(low, high + 1, (), generator=self.env.generator))
        return next(self.drawn[self.devices])

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """The learning reward, GAE over the episodes, the epochs of minibatch steps, the input norms."""
        batch["next", "reward"] = learning_reward(batch, self.algo)
        estimate_advantages(self.agent, batch)
        loss = self.agent.loss
        data = batch.reshape(-1).select(*loss.in_keys, "advantage", "value_target", BLOCK, strict=False)
        means = ppo_update(loss, self.optimizer, data, self.algo, self.generator)
        update_input_norms(self.agent, batch)
        self.schedule.step()
        row = {
            "loss_value": means["loss_critic"],
            "loss_actor": means["loss_objective"],
            "entropy": means["entropy"],
            "kl": means["kl_approx"],
            "clip_fraction": means["clip_fraction"],
        }
        if self.algo.train_devices is not None:
            row["train_devices"] = self.devices
        return row

"""Greedy's candidate actions as a TorchRL transform: a `RISUAVEnv` becomes an env with a
discrete action, usable by any TorchRL algorithm for discrete actions (DQN, PPO with a
categorical policy, ...).

    env = TransformedEnv(RISUAVEnv(SystemConfig(), batch_size=(8,)), CandidateActions())
    env.action_spec                       # Categorical(K), K = N + 2
    env.rollout(120)["candidate_observation"]

After every reset and step the transform writes the K candidates of the new state
(`ris_torchrl.policies.GreedyCandidates`: Greedy's action, one per device, Greedy's with a
whole-slot charge) under ``("candidates", "discrete")`` and ``("candidates", "params")``, and a
flat observation ``"candidate_observation"`` (`ris_torchrl.modules.ppo.FlatInput`: the env's
observation, the slot / T, each candidate's charging time / t_d and its device's AoI / T, the
one-hot device of Greedy's candidate). On the way in, the chosen index becomes the env's hybrid
action of that candidate (as TorchRL's ``ActionDiscretizer`` maps its index to a continuous
action); the env's own action leaves the specs: only the index is an action. A policy trained on
the transformed env acts on the env itself through `candidate_policy` (what a method's
evaluation on plain `RISUAVEnv` episodes needs).
"""

from __future__ import annotations

from collections.abc import Callable

from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torchrl.data import Categorical, Composite, OneHot, Unbounded
from torchrl.envs.transforms import Transform, TransformedEnv

from .envs import RISUAVEnv
from .envs.ris_uav import PARAMS_PER_DEVICE
from .modules.ppo import DISCRETE, PARAMS, FlatInput, candidate_action
from .policies import GreedyCandidates

CANDIDATES = ("candidates", "discrete"), ("candidates", "params")


class CandidateActions(Transform):
    """``RISUAVEnv`` -> a discrete action ``action_key`` over Greedy's K candidate actions
    (``Categorical(K)``, or ``OneHot(K)`` with ``one_hot``), with the flat features of the
    candidates as the observation ``observation_key``. ``margin`` is Greedy's (`GreedyCandidates`).
    With the default ``action_key="action"`` the index takes the place of the env's hybrid
    ``"action"``, so TorchRL's defaults (``QValueActor``, ``DQNLoss``, ``ProbabilisticActor``) apply."""

    def __init__(
        self,
        action_key: NestedKey = "action",
        observation_key: NestedKey = "candidate_observation",
        one_hot: bool = False,
        margin: float = 2.0,
    ):
        super().__init__(in_keys_inv=[DISCRETE, PARAMS], out_keys_inv=[action_key])
        self.action_key, self.observation_key, self.one_hot, self.margin = action_key, observation_key, one_hot, margin
        self._features = None

    @property
    def base(self) -> RISUAVEnv:
        """The `RISUAVEnv` under the transform."""
        env = self.parent.base_env if self.parent is not None else None
        if not isinstance(env, RISUAVEnv):
            raise TypeError(f"CandidateActions needs a RISUAVEnv under it, got {type(env).__name__}")
        return env

    @property
    def features(self) -> FlatInput:
        """The module writing the candidates and ``observation_key`` (built on first use)."""
        if self._features is None:
            env = self.base
            self._features = FlatInput(env.config.n_slots, GreedyCandidates(env, self.margin), self.observation_key)
        return self._features

    @property
    def size(self) -> int:
        """K, the number of candidates."""
        return self.base.config.n_devices + 2

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self.features(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self.features(tensordict_reset)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        pick = tensordict[self.action_key]
        if self.one_hot:
            pick = pick.long().argmax(-1)
        discrete, params = candidate_action(tensordict[CANDIDATES[0]], tensordict[CANDIDATES[1]], pick)
        if self.action_key == DISCRETE[0]:  # the index in the hybrid action's place: the env reads its own
            tensordict = tensordict.exclude(self.action_key)
        tensordict[DISCRETE], tensordict[PARAMS] = discrete, params
        return tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        env, batch = self.base, self.parent.batch_size
        n, k = env.config.n_devices, self.size
        width = self.features.in_features(env.observation_spec["observation"].shape[-1])
        observation_spec[self.observation_key] = Unbounded((*batch, width), device=env.device)
        observation_spec[CANDIDATES[0]] = Categorical(n, (*batch, k), device=env.device)
        observation_spec[CANDIDATES[1]] = Unbounded((*batch, k, PARAMS_PER_DEVICE * n), device=env.device)
        return observation_spec

    def transform_input_spec(self, input_spec: Composite) -> Composite:
        batch, k = self.parent.batch_size, self.size
        del input_spec["full_action_spec", DISCRETE[0]]  # the env's own action: written by the transform
        spec = OneHot(k, (*batch, k)) if self.one_hot else Categorical(k, batch)
        input_spec["full_action_spec", self.action_key] = spec.to(input_spec.device)
        return input_spec


def candidate_policy(env: RISUAVEnv, policy: Callable[[TensorDictBase], TensorDictBase], **options) -> Callable:
    """``policy``, an index policy of the transformed env (it reads ``observation_key`` and
    writes ``action_key``), as a policy of ``env`` itself: the candidates of the state,
    ``policy``'s index, the env's hybrid action of that candidate. ``options``: the transform's."""
    transform = CandidateActions(**options)
    transformed = TransformedEnv(env, transform)  # the transform reads the env's layout and specs
    features = transform.features  # built while the transform is in ``transformed``
    del transformed

    def act(tensordict: TensorDictBase) -> TensorDictBase:
        chosen = transform.inv(policy(features(tensordict)))
        return tensordict.update(chosen.select(DISCRETE, PARAMS))

    return act


__all__ = ["CandidateActions", "candidate_policy"]

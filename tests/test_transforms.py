"""`CandidateActions`: a `RISUAVEnv` as a discrete-action TorchRL env over Greedy's candidates,
trained by TorchRL's own DQN and PPO with no other project code."""

from __future__ import annotations

import pytest
import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import Compose, RewardScaling, TransformedEnv, check_env_specs
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MLP, EGreedyModule, ProbabilisticActor, QValueActor, ValueOperator
from torchrl.objectives import ClipPPOLoss, DQNLoss, SoftUpdate
from torchrl.objectives.value import GAE

from ris_torchrl.envs import RISUAVEnv, SystemConfig
from ris_torchrl.policies import GreedyPolicy, RandomPolicy
from ris_torchrl.transforms import CandidateActions, candidate_policy

SMALL = SystemConfig(n_devices=5, n_slots=40)
EVAL_SEED = 123


def candidate_env(config=SMALL, batch=16, seed=EVAL_SEED, *transforms, **options):
    env = RISUAVEnv(config, batch_size=(batch,), seed=seed)
    return TransformedEnv(env, Compose(CandidateActions(**options), *transforms))


def episode_return(env, policy) -> float:
    """Mean return of one episode of each of the env's batch, the policy deterministic."""
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(SMALL.n_slots, policy, break_when_any_done=False)
    return rollout["next", "reward"].sum(-2).mean().item()


def always(index):
    def policy(tensordict):
        tensordict["action"] = torch.full(tensordict.shape, index, dtype=torch.long)
        return tensordict

    return policy


@pytest.mark.parametrize("one_hot", [False, True])
def test_specs_and_a_discrete_action_of_k_candidates(one_hot):
    env = candidate_env(SMALL, 3, 0, one_hot=one_hot)
    check_env_specs(env)
    assert env.action_keys == ["action"]
    k = SMALL.n_devices + 2
    assert env.action_spec_unbatched.shape == ((k,) if one_hot else ())
    rollout = env.rollout(4)
    assert rollout["candidates", "discrete"].shape == (3, 4, k)
    assert ("action", "discrete") not in rollout.keys(True)  # the env's own action is the transform's business


def test_candidate_zero_is_greedys_action_step_for_step():
    """Always choosing candidate 0 reproduces Greedy on the env itself, reward for reward; another
    candidate does not (the index reaches the env)."""
    base = RISUAVEnv(SMALL, batch_size=(4,), seed=EVAL_SEED)
    with torch.no_grad():
        greedy = base.rollout(SMALL.n_slots, GreedyPolicy(base), break_when_any_done=False)
        chosen = candidate_env(SMALL, 4).rollout(SMALL.n_slots, always(0), break_when_any_done=False)
        other = candidate_env(SMALL, 4).rollout(SMALL.n_slots, always(1), break_when_any_done=False)
    assert torch.equal(chosen["next", "reward"], greedy["next", "reward"])
    assert torch.equal(chosen["next", "uav_position"], greedy["next", "uav_position"])
    assert not torch.equal(other["next", "reward"], greedy["next", "reward"])


def test_base_policy_acts_on_the_env_itself():
    """`candidate_policy`: an index policy of the transformed env, acting on the
    `RISUAVEnv` itself, is the candidate it picks: candidate 0 is Greedy, reward for reward."""
    base, reference = (RISUAVEnv(SMALL, batch_size=(4,), seed=EVAL_SEED) for _ in range(2))
    policy = candidate_policy(base, always(0))
    with torch.no_grad():
        acted = base.rollout(SMALL.n_slots, policy, break_when_any_done=False)
        greedy = reference.rollout(SMALL.n_slots, GreedyPolicy(reference), break_when_any_done=False)
    assert torch.equal(acted["next", "reward"], greedy["next", "reward"])
    assert torch.equal(acted["next", "uav_position"], greedy["next", "uav_position"])


def levels() -> tuple[float, float]:
    """Random's return on the env itself and that of a uniform choice among the candidates."""
    torch.manual_seed(0)
    base = RISUAVEnv(SMALL, batch_size=(16,), seed=EVAL_SEED)
    random = episode_return(base, RandomPolicy(base))
    env = candidate_env()
    uniform = episode_return(env, lambda td: td.set("action", torch.randint(0, SMALL.n_devices + 2, td.shape)))
    return random, uniform


@pytest.mark.e2e  # trains TorchRL's DQN to its target (about 25 s)
def test_torchrl_dqn_learns_on_the_candidates():
    """TorchRL's ``QValueActor``, ``EGreedyModule``, ``DQNLoss``, ``SoftUpdate``, replay buffer and
    collector, on the transformed env with TorchRL's ``RewardScaling``: far above Random and above
    a uniform choice among the candidates."""
    torch.manual_seed(0)
    env = candidate_env(SMALL, 16, 0, RewardScaling(0.0, 0.01))
    spec = env.action_spec_unbatched
    width = env.observation_spec["candidate_observation"].shape[-1]
    actor = QValueActor(
        MLP(in_features=width, out_features=spec.space.n, num_cells=[64, 64]),
        in_keys=["candidate_observation"],
        spec=spec,
    )
    explore = TensorDictSequential(actor, EGreedyModule(spec, eps_init=1.0, eps_end=0.05, annealing_num_steps=8000))
    loss = DQNLoss(actor, action_space=spec, delay_value=True)
    loss.make_value_estimator(gamma=0.95)
    target = SoftUpdate(loss, eps=0.99)
    optimizer = torch.optim.Adam(loss.parameters(), lr=1e-3)
    buffer = ReplayBuffer(storage=LazyTensorStorage(20_000), batch_size=256)
    for batch in Collector(env, explore, frames_per_batch=640, total_frames=16_000):
        buffer.extend(batch.reshape(-1))
        for _ in range(60):
            out = loss(buffer.sample())
            optimizer.zero_grad()
            out["loss"].backward()
            optimizer.step()
            target.step()
        explore[1].step(batch.numel())
    random, uniform = levels()
    trained = episode_return(candidate_env(), actor)
    assert trained > uniform + 100 and trained > random + 0.3 * abs(random), (trained, uniform, random)


@pytest.mark.e2e  # trains TorchRL's PPO to its target (about 20 s)
def test_torchrl_ppo_learns_on_the_candidates():
    """TorchRL's ``ProbabilisticActor`` (categorical), ``ValueOperator``, ``GAE``, ``ClipPPOLoss``
    and collector on the transformed env: far above Random and above a uniform choice."""
    torch.manual_seed(0)
    env = candidate_env(SMALL, 32, 0, RewardScaling(0.0, 0.01))
    spec = env.action_spec_unbatched
    width = env.observation_spec["candidate_observation"].shape[-1]

    def mlp(out):
        return MLP(in_features=width, out_features=out, num_cells=[64, 64], activation_class=torch.nn.Tanh)

    logits = TensorDictModule(mlp(spec.space.n), in_keys=["candidate_observation"], out_keys=["logits"])
    actor = ProbabilisticActor(
        logits, in_keys=["logits"], distribution_class=torch.distributions.Categorical, spec=spec, return_log_prob=True
    )
    value = ValueOperator(mlp(1), in_keys=["candidate_observation"])
    loss = ClipPPOLoss(actor, value, entropy_coeff=0.01, normalize_advantage=True)
    advantage = GAE(gamma=0.95, lmbda=0.95, value_network=value)
    optimizer = torch.optim.Adam(loss.parameters(), lr=1e-3)
    frames = 32 * SMALL.n_slots
    for batch in Collector(env, actor, frames_per_batch=frames, total_frames=25 * frames):
        with torch.no_grad():
            advantage(batch)
        data = batch.reshape(-1)
        for _ in range(4):
            for index in torch.randperm(data.numel()).split(256):
                out = loss(data[index])
                optimizer.zero_grad()
                (out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]).backward()
                torch.nn.utils.clip_grad_norm_(loss.parameters(), 0.5)
                optimizer.step()
    random, uniform = levels()
    trained = episode_return(candidate_env(), actor)
    assert trained > uniform + 100 and trained > random + 0.3 * abs(random), (trained, uniform, random)

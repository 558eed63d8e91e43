"""P-DQN, MP-DQN and P-DDPG learn the hybrid contextual bandit of ``hybrid_tasks``."""

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType, check_env_specs, set_exploration_type

from hybrid_tasks import HybridBandit
from ris_torchrl.learner import Learner
from ris_torchrl.modules import HybridEGreedyModule, make_pddpg_modules, make_pdqn_modules
from ris_torchrl.objectives import PDDPGLoss, PDQNLoss
from ris_torchrl.replay import make_replay_buffer

FRAMES, NUM_ENVS, UPDATES_PER_BATCH = 2560, 64, 8


def train(agent: str, seed: int = 0):
    """Trains on the bandit with PER; returns the env and the greedy policy."""
    torch.manual_seed(seed)
    env = HybridBandit(NUM_ENVS)
    env.set_seed(seed)
    sizes = dict(param_sizes=env.param_sizes, actor_hidden_sizes=(64, 64), critic_hidden_sizes=(64, 64))
    if agent == "pddpg":
        modules = make_pddpg_modules(env.observation_spec, env.action_spec, **sizes)
        loss = PDDPGLoss(modules.actor, modules.critic, inverting_gradients=True)
        scores_key = "action_scores"
    else:
        modules = make_pdqn_modules(env.observation_spec, env.action_spec, multipass=agent == "mpdqn", **sizes)
        loss = PDQNLoss(modules.actor, modules.critic)
        scores_key = None
    loss.make_value_estimator(gamma=0.9)
    exploration = HybridEGreedyModule(
        env.action_spec, 1.0, 0.1, FRAMES // 2, param_noise_std=0.1, scores_key=scores_key
    )
    buffer = make_replay_buffer(10_000, 128, generator=torch.Generator().manual_seed(seed))
    learner = Learner.adam(
        loss, buffer, critic_lr=1e-3, actor_lr=1e-3, tau=0.1, beta_steps=FRAMES // NUM_ENVS * UPDATES_PER_BATCH
    )
    collector = Collector(
        env,
        TensorDictSequential(modules.policy, exploration),
        frames_per_batch=NUM_ENVS,
        total_frames=FRAMES,
        auto_register_policy_transforms=False,
    )
    for data in collector:
        learner.store(data)
        exploration.step(data.numel())
        learner.learn(UPDATES_PER_BATCH)
    collector.shutdown()
    return env, modules.policy


def fractions_of_optimum(env, policy, n=2048):
    """Mean reward of the greedy and of the uniform random policy, over the optimal mean reward."""
    contexts = env.sample_contexts(n)
    td = TensorDict(observation=contexts, batch_size=[n])
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        policy(td)
    greedy = env.reward(contexts, td["action", "discrete"], td["action", "params"])
    random_params = env.low + torch.rand(n, len(env.low)) * (env.high - env.low)
    random = env.reward(contexts, torch.randint(len(env.param_sizes), (n,)), random_params)
    optimum = env.optimal_reward(contexts).mean()
    return (greedy.mean() / optimum).item(), (random.mean() / optimum).item()


def test_bandit_optimum_is_attained_by_the_analytic_action():
    env = HybridBandit(8)
    check_env_specs(env)
    contexts = env.sample_contexts(256)
    best_unit = 0.6 * contexts @ env.target_directions.T
    best_params = env.low + (best_unit + 1) * (env.high - env.low) / 2
    best_discrete = env.base_values(contexts).argmax(-1)
    optimum = env.optimal_reward(contexts)
    torch.testing.assert_close(env.reward(contexts, best_discrete, best_params), optimum)
    other = (best_discrete + 1) % len(env.param_sizes)
    assert (env.reward(contexts, other, best_params) <= optimum).all()
    assert (env.reward(contexts, best_discrete, best_params + 0.1) < optimum).all()


@pytest.mark.parametrize("agent", ["pdqn", "mpdqn"])
def test_pdqn_family_reaches_95_percent_of_the_optimum(agent):
    fraction, random_fraction = fractions_of_optimum(*train(agent))
    print(f"{agent}: {fraction:.3f} of optimal (random: {random_fraction:.3f})")
    assert fraction >= 0.95


def test_pddpg_is_clearly_above_random():
    fraction, random_fraction = fractions_of_optimum(*train("pddpg"))
    print(f"pddpg: {fraction:.3f} of optimal (random: {random_fraction:.3f})")
    assert random_fraction < 0.2
    assert fraction >= 0.8

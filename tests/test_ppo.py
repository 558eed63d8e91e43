"""Hybrid PPO (``algo=hppo``): the masked log-probabilities, the ratio before the first step, any
hybrid env, exact resume and validation selection (with the off-policy loop's), and learning on a
reduced scenario."""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.modules import TanhNormal

import ris_torchrl.train as ris_train
from hybrid_tasks import HybridBandit, ToyHybridGym
from ris_torchrl import RISUAVEnv, SystemConfig, checkpoint
from ris_torchrl.envs import HybridGymEnv
from ris_torchrl.hppo import build_hppo, estimate_advantages, policy_factory, update_input_norms
from ris_torchrl.modules.hybrid_distribution import BLOCK
from ris_torchrl.modules.layout import HybridActionLayout
from ris_torchrl.modules.ppo import LOG_PROB_KEYS, MIN_INPUT_SCALE, RunningInputNorm, input_norms

SMOKE = ["trainer=smoke", "trainer.progress=false", "threads=1"]


OWN_METHOD = Path(__file__).parents[1] / "docs" / "tutorials" / "own_method"


def config(*overrides: str):
    with initialize_config_module("ris_torchrl.conf", version_base=None):
        return compose("config", overrides=[*SMOKE, *overrides])


def hppo_algo(*overrides: str):
    return config("algo=hppo", *overrides).algo


def collect(env, policy, frames: int):
    collector = Collector(env, policy, frames_per_batch=frames, total_frames=-1, auto_register_policy_transforms=False)
    return next(iter(collector))


def test_the_stored_log_prob_counts_the_chosen_block_only():
    """Each sample's stored parameter log-prob equals a TanhNormal over its chosen block alone,
    built here from the actor's loc and scale (blocks of sizes 1, 2, 1 with mixed bounds)."""
    torch.manual_seed(0)
    env = HybridBandit(num_envs=32)
    parts = build_hppo(hppo_algo("algo.network=mlp", "algo.hidden_sizes=[16,16]"), env)
    batch = parts.policy(env.reset())
    layout = HybridActionLayout.from_spec(env.action_spec, env.param_sizes)
    starts = torch.tensor([0, 1, 3, 4])
    for i in range(batch.shape[0]):
        k = batch["action", "discrete"][i].item()
        block = slice(starts[k].item(), starts[k + 1].item())
        loc, scale = batch["dist", "params", "loc"][i, block], batch["dist", "params", "scale"][i, block]
        alone = TanhNormal(loc, scale, low=layout.low[block], high=layout.high[block])
        expected = alone.log_prob(batch["action", "params"][i, block])
        assert batch[LOG_PROB_KEYS[1]][i].item() == pytest.approx(expected.item(), abs=1e-4)


@pytest.mark.parametrize("network", ["mlp", "attention"])
@pytest.mark.parametrize("action", ["hybrid", "candidates"])
def test_the_ratio_is_one_before_the_first_gradient_step(action, network):
    env = RISUAVEnv(SystemConfig(n_slots=8, n_devices=4, resample_layout=True), batch_size=(6,), seed=0)
    algo = hppo_algo(f"algo.action={action}", "algo.greedy_prior=1.0", f"algo.network={network}")
    parts = build_hppo(algo, env)
    batch = collect(env, parts.policy, 48)
    estimate_advantages(parts, batch)
    with torch.no_grad():
        out = parts.loss(batch.reshape(-1))
    assert out["mean_ratio"].item() == pytest.approx(1.0, abs=1e-5)
    assert out["max_ratio"].item() == pytest.approx(1.0, abs=1e-5)


def test_the_running_input_norm_standardises_by_everything_it_was_shown():
    """After two updates, loc and scale are the mean and (population) std of both batches
    together; a constant input gets the floor scale; before any update it is the identity."""
    torch.manual_seed(0)
    norm = RunningInputNorm("x", 3)
    x = torch.rand(5, 3)
    assert torch.equal(norm(TensorDict(x=x))["x_normalized"], x)
    first, second = torch.rand(40, 3) * 4 + 1, torch.rand(7, 2, 3)
    first[:, 2], second[..., 2] = 0.5, 0.5
    norm.update(first)
    norm.update(second)
    seen = torch.cat([first, second.reshape(-1, 3)])
    assert torch.allclose(norm.loc[:2], seen.mean(0)[:2], atol=1e-6)
    assert torch.allclose(norm.scale[:2], seen.std(0, unbiased=False)[:2], atol=1e-6)
    assert norm.scale[2].item() == pytest.approx(MIN_INPUT_SCALE)
    assert torch.allclose(norm(TensorDict(x=x))["x_normalized"], (x - norm.loc) / norm.scale)


@pytest.mark.parametrize("network", ["mlp", "attention"])
@pytest.mark.parametrize("action", ["hybrid", "candidates"])
def test_normalised_inputs_move_between_generations_only(action, network):
    """``algo.obs_norm``: after a generation's update the norms hold that generation's
    statistics (per feature, over samples and tokens), the loss sees them (the ratio at the next
    generation's first step is 1), and the evaluation policy built from the actor's parameters
    acts as the actor does."""
    env = RISUAVEnv(SystemConfig(n_slots=8, n_devices=4, resample_layout=True), batch_size=(6,), seed=0)
    algo = hppo_algo(f"algo.action={action}", f"algo.network={network}", "algo.obs_norm=true")
    parts = build_hppo(algo, env)
    norms = input_norms(parts.actor) + input_norms(parts.value)
    assert len(norms) == 2
    batches = iter(
        Collector(env, parts.policy, frames_per_batch=48, total_frames=-1, auto_register_policy_transforms=False)
    )
    first = next(batches)
    estimate_advantages(parts, first)
    update_input_norms(parts, first)
    policy_key = norms[0].in_keys[0]
    seen = first[policy_key].reshape(-1, norms[0].loc.shape[-1])
    assert torch.allclose(norms[0].loc, seen.mean(0), atol=1e-6)
    assert norms[0].count.item() == seen.shape[0] == (48 if network == "mlp" else 48 * first[policy_key].shape[-2])
    assert norms[1].count.item() > 0  # the value's
    second = next(batches)
    estimate_advantages(parts, second)
    with torch.no_grad():
        out = parts.loss(second.reshape(-1))
    assert out["max_ratio"].item() == pytest.approx(1.0, abs=1e-5)
    params = {"actor": TensorDict.from_module(parts.actor).data.clone()}
    evaluation = policy_factory(algo)(params)(env)
    state = env.reset()
    with torch.no_grad():
        normalized = f"{policy_key}_normalized"
        assert torch.allclose(evaluation(state.clone())[normalized], parts.policy(state.clone())[normalized])


def test_hppo_steps_any_hybrid_gym_env():
    """On a gymnasium env with a Tuple(Discrete, Tuple(Box...)) action: collect, one gradient
    step changes the actor, and the chosen blocks' parameters stay inside their Boxes."""
    torch.manual_seed(0)
    env = HybridGymEnv(ToyHybridGym("tuple"))
    parts = build_hppo(hppo_algo("algo.network=mlp", "algo.hidden_sizes=[16,16]"), env)
    batch = collect(env, parts.policy, 20)
    low, high = env.action_spec["action", "params"].space.low, env.action_spec["action", "params"].space.high
    assert ((batch["action", "params"] >= low) & (batch["action", "params"] <= high)).all()
    before = TensorDict.from_module(parts.actor).data.clone()
    estimate_advantages(parts, batch)
    out = parts.loss(batch)
    optimizer = torch.optim.Adam(parts.loss.parameters(), lr=1e-2)
    (out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]).backward()
    optimizer.step()
    after = TensorDict.from_module(parts.actor).data
    assert not all(torch.equal(a, b) for a, b in zip(before.values(True, True), after.values(True, True)))


def metrics_values(run_dir):
    """metrics.csv without its wall-time columns."""
    rows = list(csv.DictReader((run_dir / "metrics.csv").open()))
    return [{k: v for k, v in row.items() if not k.endswith("_s")} for row in rows]


RESUMED_RUNS = {
    "hppo": ["algo=hppo", "trainer.envs=8", "algo.minibatch_size=64", "algo.epochs=2"],
    "hppo_mlp": ["algo=hppo", "algo.network=mlp", "trainer.envs=8", "algo.minibatch_size=64", "algo.epochs=2"],
    "hppo_candidates": ["algo=hppo_candidates", "trainer.envs=8", "algo.minibatch_size=64", "algo.epochs=2"],
    "generalist": ["algo=generalist", "trainer.envs=8", "algo.minibatch_size=64", "algo.epochs=2"],
    "generalist_device_counts": [
        "algo=generalist",
        "algo.train_devices=[3,12]",
        "trainer.envs=8",
        "algo.minibatch_size=64",
        "algo.epochs=2",
    ],
    "ipdqn": ["algo=ipdqn"],
    # a method from outside the package: the "Add your own method" tutorial's
    "candidate_dqn": ["algo=candidate_dqn", f"hydra.searchpath=[file://{OWN_METHOD}/conf]"],
}


@pytest.mark.e2e  # two ris-train runs in process per method
@pytest.mark.parametrize("algo", RESUMED_RUNS)
def test_resume_from_a_checkpoint_gives_the_uninterrupted_run(tmp_path, monkeypatch, algo):
    """The checkpoint of generation 2 (copied aside during an uninterrupted 4-generation run),
    resumed, reproduces that run's metrics and summary value for value (every loop, through
    the harness, and a method of a user's); the returned policy is the one of the best
    validation return."""
    monkeypatch.syspath_prepend(str(OWN_METHOD))  # candidate_dqn.py, importable as a user's would be
    overrides = [*RESUMED_RUNS[algo], "trainer.generations=4", "trainer.eval_every=1"]
    save = checkpoint.save_atomic

    def save_and_copy(state, file):
        written = save(state, file)
        if state["generation"] == 2:
            shutil.copytree(tmp_path / "run", tmp_path / "at2")
        return written

    monkeypatch.setattr(checkpoint, "save_atomic", save_and_copy)
    summary = ris_train.train(config(*overrides), tmp_path / "run")
    resumed = ris_train.train(config(*overrides, f"resume={tmp_path / 'at2'}"), tmp_path / "at2")
    assert metrics_values(tmp_path / "at2") == metrics_values(tmp_path / "run")
    assert resumed == summary
    rows = metrics_values(tmp_path / "run")
    best = max(rows, key=lambda row: float(row["val_return"]))
    assert summary["selected_generation"] == int(best["generation"])
    assert summary["return"] == pytest.approx(float(best["eval_return"]))  # the selected policy, re-evaluated
    cfg = config(*overrides)
    if OmegaConf.select(cfg, "algo.train_devices"):  # each generation on its own drawn device count
        counts = [int(row["train_devices"]) for row in rows]
        assert len(set(counts)) > 1 and all(3 <= n <= 12 for n in counts), counts
    elif OmegaConf.select(cfg, "algo.obs_norm", default=False):  # the norms saw every state (every token)
        loss = checkpoint.load(tmp_path / "run")["agent"]["loss"]
        counts = {key.split("_")[0]: value.item() for key, value in loss.items() if key.endswith(".count")}
        n, attention = cfg.env.n_devices, cfg.algo.network == "attention"
        tokens = {
            "actor": (n + 2 if cfg.algo.action == "candidates" else n) if attention else 1,
            "critic": n if attention else 1,
        }
        assert counts == {part: 4 * 8 * cfg.env.n_slots * per_state for part, per_state in tokens.items()}, counts


@pytest.mark.e2e  # trains hybrid PPO to its target (about 30 s beside two runs)
def test_hppo_learns_a_reduced_scenario_far_beyond_random(tmp_path):
    """Three devices in 200 m x 200 m, 24 slots: 25 generations of 64 episodes take
    hybrid PPO's evaluation return more than half of the way from Random's to Greedy's."""
    area = ["env.x_max=200", "env.y_max=200", "env.ris_positions=[[100,100,20]]"]
    scenario = ["env.n_devices=3", "env.n_slots=24", *area, "trainer.eval_episodes=16"]
    training = [
        "trainer.envs=64",
        "algo.minibatch_size=512",
        "algo.lr=3e-3",
        "trainer.generations=25",
        "trainer.eval_every=5",
    ]
    learned = ris_train.train(config("algo=hppo", *scenario, *training), tmp_path / "hppo")
    random = ris_train.train(config("algo=random", *scenario), tmp_path / "random")
    greedy = ris_train.train(config("algo=greedy", *scenario), tmp_path / "greedy")
    assert learned["return"] > random["return"] + 0.5 * (greedy["return"] - random["return"]), (learned, random, greedy)


@pytest.mark.e2e  # a ris-train run in process per method
@pytest.mark.parametrize("algo", ["hppo_candidates", "generalist"])
def test_with_the_learned_part_off_the_candidates_policy_is_greedy(tmp_path, algo):
    """``algo.lr=0``: the logits stay at the prior, so the deterministic policy takes Greedy's own
    candidate in every slot and evaluates exactly as Greedy (the generalist on its random layouts)."""
    learned = ris_train.train(config(f"algo={algo}", "algo.lr=0", "trainer.envs=8"), tmp_path / "off")
    layouts = ["env.resample_layout=true"] if algo == "generalist" else []
    greedy = ris_train.train(config("algo=greedy", *layouts), tmp_path / "greedy")
    assert {k: learned[k] for k in ("aoi", "energy_per_slot", "return")} == {
        k: greedy[k] for k in ("aoi", "energy_per_slot", "return")
    }


def test_the_loss_entropy_counts_the_chosen_block_only():
    """TorchRL's ClipPPOLoss on the hybrid actor reports the categorical's entropy plus the chosen
    block's Gaussian entropies, 0.5 log(2 pi e sigma^2) per entry, computed here by hand."""
    torch.manual_seed(0)
    env = HybridBandit(num_envs=32)
    agent = build_hppo(hppo_algo("algo.network=mlp", "algo.hidden_sizes=[16,16]"), env)
    with torch.no_grad():  # as collected
        batch = agent.policy(env.reset())
    batch["advantage"], batch["value_target"] = torch.randn(32, 1), torch.randn(32, 1)
    out = agent.loss(batch.select(*agent.loss.in_keys, "advantage", "value_target", BLOCK, strict=False))
    logits = batch["dist", "discrete", "logits"].log_softmax(-1)
    categorical = -(logits.exp() * logits).sum(-1)
    gaussian = 0.5 * torch.log(2 * math.pi * math.e * batch["dist", "params", "scale"] ** 2)
    starts = [0, 1, 3, 4]  # the bandit's blocks: sizes 1, 2, 1
    chosen = [gaussian[i, starts[k] : starts[k + 1]].sum() for i, k in enumerate(batch["action", "discrete"].tolist())]
    expected = (categorical + torch.stack(chosen)).mean()
    assert out["entropy"].item() == pytest.approx(expected.item(), rel=1e-5)


def test_the_hybrid_actor_refuses_a_process_that_aggregates_log_probs():
    """The hybrid actor reads one log-prob per component and leaves TensorDict's process-wide
    switch as it is: under aggregated log-probs it is refused with one line naming the switch."""
    from tensordict.nn import composite_lp_aggregate, set_composite_lp_aggregate

    env = RISUAVEnv(SystemConfig(n_slots=4), batch_size=(2,))
    with set_composite_lp_aggregate(True):
        with pytest.raises(ValueError, match=r"composite_lp_aggregate\(\)=True is invalid"):
            build_hppo(hppo_algo("algo.network=mlp"), env)
        assert composite_lp_aggregate()  # the caller's choice is not overwritten


@pytest.mark.e2e  # a ris-train run in process
def test_a_run_started_from_another_starts_from_the_networks_it_returned(tmp_path):
    """``algo.init_from``: the method's actor and value are the returned ones of that run (input
    norms included), where a fresh start's are not; a directory without a checkpoint is refused."""
    from ris_torchrl.hppo import HybridPPOMethod
    from ris_torchrl.settings import run_settings

    overrides = ["algo=generalist", "trainer.envs=8", "algo.minibatch_size=64", "algo.epochs=1"]
    ris_train.train(config(*overrides, "trainer.generations=2"), tmp_path / "first")
    returned = checkpoint.load(tmp_path / "first")

    def method(*more: str) -> HybridPPOMethod:
        settings = run_settings(config(*overrides, "seed=1", *more))
        return HybridPPOMethod(settings.algo, settings.trainer, settings.system, settings.seed)

    def same(params: TensorDict, stored: dict) -> bool:
        stored = TensorDict(stored, batch_size=[])
        return all(torch.equal(params.get(key), stored.get(key)) for key in stored.keys(True, True))

    tuned = method(f"algo.init_from={tmp_path / 'first'}")
    started = tuned.current()
    assert same(started["actor"], returned["best_actor"]) and same(started["critic"], returned["best_critic"])
    # what the loss trains is what the collection policy runs: the loaded values, and one update moves them
    assert same(tuned.agent.loss.actor_network_params.data, returned["best_actor"])
    tuned.update(tuned.collect())
    assert not same(tuned.current()["actor"], returned["best_actor"])
    fresh = method().current()
    assert not same(fresh["actor"], returned["best_actor"]) and not same(fresh["critic"], returned["best_critic"])
    with pytest.raises(ValueError, match="algo.init_from"):
        run_settings(config(*overrides, f"algo.init_from={tmp_path / 'nowhere'}"))

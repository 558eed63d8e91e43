"""``ris-train``: train one method on the RIS-UAV system, from config to results, top to bottom.

    ris-train algo=ipdqn                 # the paper's AO-IPDQN
    ris-train algo=pdqn trainer=smoke    # the whole pipeline in seconds

The run directory receives ``config.yaml``, ``metrics.csv`` (one row per generation),
``checkpoint.pt``, ``summary.json`` (final evaluation) and the plots ``convergence.png`` and
``trajectory.png``.
"""

from __future__ import annotations

import argparse
import copy
import csv
import io
import json
import math
import random
import signal
import sys
import threading
import time
from pathlib import Path

import hydra
import matplotlib
import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.checkpoint import GlobalRNGState
from torchrl.collectors import Collector
from torchrl.record.loggers import get_logger
from tqdm import tqdm

from . import checkpoint, conf
from .agents import HEURISTICS, Agent, build_agent, make_population
from .collectors import EvolutionaryCollector, Population, actor_parameters
from .envs import RISUAVEnv, SystemConfig
from .evaluation import evaluate, save_trajectory
from .plotting import plot_curves
from .replay import make_replay_buffer
from .settings import check_settings

conf.register_configs()


def learning_reward(transitions, algo: DictConfig) -> torch.Tensor:
    """The reward the learner sees: the env's, plus (``algo.aoi_shaping``) the potential-based
    shaping gamma Phi(s') - Phi(s) with Phi = -mean AoI / (1 - gamma), times ``algo.reward_scale``.

    Potential-based shaping keeps the optimal policies of the discounted problem (Ng, Harada and
    Russell 1999). With the ``mean`` AoI reward it turns -A[t+1] into (A[t] - A[t+1]) / (1 - gamma),
    so the values lose the large state-dependent part -A / (1 - gamma) that hides the differences
    between devices. Fitness and evaluation use the env's reward.
    """
    reward = transitions["next", "reward"]
    if algo.aoi_shaping:
        before, after = transitions["aoi_mean"], transitions["next", "aoi_mean"]
        reward = reward + ((before - algo.gamma * after) / (1 - algo.gamma)).unsqueeze(-1)
    return reward * algo.reward_scale


def heuristic_policy(algo: DictConfig, seed: int):
    """``env -> policy`` of a non-learning method, with its options from ``algo``."""
    options = {}
    if algo.name == "random":
        options = {"seed": seed}
    elif algo.name == "greedy":
        options = {"ris_waypoint": algo.ris_waypoint, "schedule": algo.schedule}
    return lambda env: HEURISTICS[algo.name](env, **options)


def greedy_policy(agent: Agent, actor_params, critic_params):
    """``env -> policy``: a copy of the agent's deterministic hybrid policy with the given actor
    and critic parameters (the critic picks the discrete action, Eq. 30; P-DDPG's policy has no
    critic: the argmax of the actor's scores picks it)."""
    copies = {}
    policy = copy.deepcopy(agent.policy, copies)  # copies: id(original) -> its copy
    for module, params in ((agent.actor, actor_params), (agent.critic, critic_params)):
        if id(module) in copies:
            params.to_module(copies[id(module)].module)
    return lambda env: policy


def train(cfg: DictConfig, run_dir: str | Path) -> dict:
    """Train (or, for a heuristic, evaluate) ``cfg.algo`` and write the run directory; returns the summary."""
    check_settings(cfg)  # every bad setting fails here, before anything is written
    system, algo, trainer = SystemConfig.from_config(cfg.env), cfg.algo, cfg.trainer
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    checkpoint.write_text_atomic(run_dir / checkpoint.CONFIG_NAME, OmegaConf.to_yaml(cfg, resolve=True))
    random.seed(cfg.seed)  # every process RNG, though the run draws from its own generators
    np.random.seed(cfg.seed)
    torch.manual_seed(cfg.seed)

    if algo.kind == "heuristic":
        summary, rollout, env = evaluate(
            heuristic_policy(algo, cfg.seed), system, trainer.eval_episodes, trainer.eval_seed, cfg.device
        )
        history = [{"generation": 0, **{f"eval_{k}": v for k, v in summary.items()}}]
        return finish(run_dir, algo.name, summary, rollout, env, history)

    # --- environment, agent, replay buffer, collector --------------------------------------
    population = algo.population
    n_envs = population + 1 if population else trainer.envs
    training = system.replace(random_start=True) if trainer.exploring_starts else system
    env = RISUAVEnv(training, batch_size=(n_envs,), device=cfg.device, seed=cfg.seed)
    frames_per_generation = n_envs * system.n_slots
    anneal_frames = int(trainer.explore_fraction * trainer.generations * frames_per_generation)
    buffer = make_replay_buffer(
        min(trainer.replay_capacity, trainer.generations * frames_per_generation),
        trainer.batch_size,
        prioritized=algo.prioritized,
        alpha=algo.alpha,
        beta=algo.beta,
        generator=torch.Generator().manual_seed(cfg.seed),
        device=env.device,
    )
    agent = build_agent(
        algo, env, buffer, anneal_frames=anneal_frames, beta_steps=trainer.generations * trainer.updates_per_generation
    )
    learner = agent.learner
    if population:
        individuals = Population(
            make_population(algo, env),
            mutation_rate=algo.mutation_rate,
            mutation_scale=algo.mutation_scale,
            mutation_fraction=algo.mutation_fraction,
            seed=cfg.seed,
            device=env.device,
        )
        collector = EvolutionaryCollector(env, agent.actor, agent.critic, individuals, exploration=agent.exploration)
    else:
        collector = Collector(
            env,
            TensorDictSequential(agent.policy, agent.exploration),
            frames_per_batch=frames_per_generation,
            total_frames=-1,
            reset_at_each_iter=True,
            auto_register_policy_transforms=False,
        )

    # --- resume ---------------------------------------------------------------------------------
    start, history = 0, []
    selected = {"actor": None, "critic": None, "val_return": float("-inf"), "generation": 0}
    if cfg.resume:
        state = checkpoint.load(cfg.resume)
        try:
            agent.load_state_dict(state["agent"])
            if population:
                collector.load_state_dict(state["collector"])
            env.generator.set_state(state["env_generator"])
            GlobalRNGState().load_state_dict(state["global_rng"])
        except (KeyError, RuntimeError, TypeError, ValueError) as error:  # another config's networks or layout
            file = checkpoint.find_checkpoint(cfg.resume)
            reason = checkpoint.error_line(error)
            raise checkpoint.RunFileError(f"{file} does not fit this run's config ({reason})") from error
        start, history = state["generation"], state["history"]
        selected = {
            **state["selection"],
            "actor": TensorDict(state["best_actor"], batch_size=[]),
            "critic": TensorDict(state["best_critic"], batch_size=[]),
        }

    def best_actor():
        """Parameters of the fittest actor of the last generation (the RL actor without a population)."""
        return individuals.best if population else actor_parameters(agent.actor.module)

    def current():
        """Actor and critic parameters of the current policy (the generation's fittest actor)."""
        return best_actor(), actor_parameters(agent.critic.module)

    def returned():
        """Actor and critic parameters of the policy the run returns: the best on validation so far."""
        return (selected["actor"], selected["critic"]) if selected["actor"] is not None else current()

    def save_checkpoint(generation: int) -> None:
        actor, critic = returned()
        checkpoint.save_atomic(
            {
                "generation": generation,
                "history": history,
                "agent": agent.state_dict(),
                "best_actor": actor.to_dict(),
                "best_critic": critic.to_dict(),
                "selection": {"val_return": selected["val_return"], "generation": selected["generation"]},
                "collector": collector.state_dict() if population else {},
                "env_generator": env.generator.get_state(),
                "global_rng": GlobalRNGState().state_dict(),  # Python, NumPy and torch
            },
            run_dir / checkpoint.CHECKPOINT_NAME,
        )
        saved["generation"] = generation

    saved = {"generation": start if cfg.resume else None}  # the generation of the checkpoint on disk
    logger = make_logger(cfg, run_dir)
    interrupted = install_interrupt_flag()
    progress = tqdm(
        range(start, trainer.generations),
        initial=start,
        total=trainer.generations,
        disable=not trainer.progress,
        desc=algo.name,
        dynamic_ncols=True,
    )
    batches = iter(collector)
    try:
        for generation in progress:
            # --- collect one generation: every individual (or env) plays one episode ---------------
            tic = time.perf_counter()
            batch = next(batches)
            learner.store(batch, reward=learning_reward(batch, algo))
            fitness = batch["next", "reward"].reshape(n_envs, -1).sum(-1)  # episode returns
            agent.exploration.step(frames_per_generation)
            rollout_s = time.perf_counter() - tic

            # --- gradient updates of the RL actor and the critic (Eqs. 34-37) ------------------------
            tic = time.perf_counter()
            learning = len(buffer) >= trainer.learning_starts
            losses = learner.learn(trainer.updates_per_generation if learning else 0)
            update_s = time.perf_counter() - tic
            check_finite(learner, losses, generation + 1, run_dir, saved["generation"])

            row = {
                "generation": generation + 1,
                "frames": (generation + 1) * frames_per_generation,
                "best_fitness": fitness.max().item(),
                "mean_fitness": fitness.mean().item(),
                "train_aoi": batch["next", "aoi_mean"].mean().item(),
                "train_energy": batch["next", "uav_energy"].mean().item(),
                "epsilon": agent.exploration.eps.item(),
                "rollout_s": rollout_s,
                "update_s": update_s,
                "loss_value": losses.get("loss_value", float("nan")),
                "loss_actor": losses.get("loss_actor", float("nan")),
            }
            if (generation + 1) % trainer.eval_every == 0 or generation + 1 == trainer.generations:
                # the fittest actor on validation episodes (for selection) and on the evaluation ones
                actor, critic = current()
                policy = greedy_policy(agent, actor, critic)
                validation, _, _ = evaluate(policy, system, trainer.eval_episodes, trainer.validation_seed, cfg.device)
                summary, _, _ = evaluate(policy, system, trainer.eval_episodes, trainer.eval_seed, cfg.device)
                row["val_return"] = validation["return"]
                row.update({f"eval_{k}": summary[k] for k in ("aoi", "energy_per_slot", "upload_rate", "return")})
                if validation["return"] > selected["val_return"]:
                    selected = {
                        "actor": actor,
                        "critic": critic,
                        "val_return": validation["return"],
                        "generation": generation + 1,
                    }
            history.append(row)
            logger.log_metrics(row, step=generation + 1)
            progress.set_postfix(
                best=f"{row['best_fitness']:.0f}", aoi=f"{row['train_aoi']:.1f}", energy=f"{row['train_energy']:.0f}"
            )
            write_metrics(run_dir, history)
            if (generation + 1) % trainer.checkpoint_every == 0 or interrupted.is_set():
                save_checkpoint(generation + 1)
            if interrupted.is_set():
                print(
                    f"\ninterrupted after generation {generation + 1}: checkpoint written to "
                    f"{run_dir / checkpoint.CHECKPOINT_NAME}; continue with resume={run_dir}",
                    file=sys.stderr,
                )
                raise KeyboardInterrupt
    finally:
        progress.close()
        signal.signal(signal.SIGINT, signal.default_int_handler)
    save_checkpoint(trainer.generations)
    summary, rollout, eval_env = evaluate(
        greedy_policy(agent, *returned()), system, trainer.eval_episodes, trainer.eval_seed, cfg.device
    )
    summary["selected_generation"] = selected["generation"]
    return finish(run_dir, algo.name, summary, rollout, eval_env, history)


class TrainingDiverged(RuntimeError):
    """A loss or a parameter became NaN or infinite; the last checkpoint on disk is the last good one."""


def check_finite(learner, losses: dict[str, float], generation: int, run_dir: Path, saved: int | None) -> None:
    """Raise `TrainingDiverged` naming the generation and the loss (or the parameters) that left
    the finite numbers; the run stops before its next checkpoint could store them (``saved``: the
    generation of the checkpoint on disk, None if there is none)."""
    bad = [name for name, value in losses.items() if not math.isfinite(value)]
    if not bad and all(torch.isfinite(p).all() for p in learner.loss.parameters()):
        return
    what = ", ".join(f"{name}={losses[name]}" for name in bad) if bad else "a network parameter"
    file = run_dir / checkpoint.CHECKPOINT_NAME
    kept = "no checkpoint was written yet" if saved is None else f"{file} keeps generation {saved}"
    raise TrainingDiverged(
        f"training diverged at generation {generation}: {what} is not finite; {kept} "
        "(lower the learning rates or algo.reward_scale)"
    )


def install_interrupt_flag() -> threading.Event:
    """The first Ctrl-C sets the returned flag: the run stops after the current generation and
    writes its checkpoint. A second Ctrl-C stops at once (the last checkpoint stays valid)."""
    flag = threading.Event()

    def handler(signum, frame):
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()
        print("\nCtrl-C: stopping after this generation (press again to stop now)", file=sys.stderr)

    signal.signal(signal.SIGINT, handler)
    return flag


def finish(run_dir: Path, name: str, summary: dict, rollout, env, history: list[dict]) -> dict:
    """Write summary.json, metrics.csv and the plots of a finished run."""
    summary = {"algo": name, **summary}
    run_dir.mkdir(parents=True, exist_ok=True)
    checkpoint.write_text_atomic(run_dir / "summary.json", json.dumps(summary, indent=2))
    write_metrics(run_dir, history)
    save_trajectory(rollout, env, run_dir / "trajectory.png", title=f"{name}: evaluation episode 0")
    evaluated = [row for row in history if "eval_aoi" in row]
    plot_curves(
        [row["generation"] for row in evaluated],
        {
            "evaluation return": [row["eval_return"] for row in evaluated],
            "evaluation average AoI": [row["eval_aoi"] for row in evaluated],
            "evaluation UAV energy per slot (J)": [row["eval_energy_per_slot"] for row in evaluated],
        },
        run_dir / "convergence.png",
    )
    return summary


def write_metrics(run_dir: Path, history: list[dict]) -> None:
    """Rewrite metrics.csv from the whole history (columns: the union of the rows' keys)."""
    columns = list(dict.fromkeys(key for row in history for key in row))
    text = io.StringIO()
    writer = csv.DictWriter(text, columns)
    writer.writeheader()
    writer.writerows(history)
    checkpoint.write_text_atomic(run_dir / "metrics.csv", text.getvalue())


def make_logger(cfg: DictConfig, run_dir: Path):
    """A TorchRL logger: CSV (default), TensorBoard or W&B, writing under the run directory."""
    backend = cfg.logger.backend
    kwargs = {}
    if backend == "wandb":  # TorchRL hands only wandb_kwargs to wandb.init
        kwargs["wandb_kwargs"] = {"project": cfg.logger.project, "mode": cfg.logger.get("mode", "offline")}
    return get_logger(backend, logger_name=str(run_dir / "logs"), experiment_name=cfg.algo.name, **kwargs)


def resolve_resume(cfg: DictConfig) -> tuple[DictConfig, Path]:
    """For ``resume=<run dir>``: the original run's config (with the other ``key=value``
    overrides on top, e.g. ``trainer.generations`` to extend a run) and directory; else the Hydra
    run dir. Config-group choices (``algo=``, ``trainer=``, ``+experiment=``) and ``hydra.*``
    keys stay the original run's."""
    if not cfg.resume:
        return cfg, Path(HydraConfig.get().runtime.output_dir)
    run_dir = checkpoint.find_checkpoint(cfg.resume).parent
    original = checkpoint.load_config(run_dir)
    hydra_config = HydraConfig.get()
    groups = set(hydra_config.runtime.choices)

    def applies(override: str) -> bool:
        key = override.split("=", 1)[0].lstrip("+~")
        return key != "resume" and key not in groups and not key.startswith("hydra.")

    given = [o for o in hydra_config.overrides.task if applies(o)]
    # current defaults < the original run < the other overrides (e.g. trainer.generations=400)
    try:
        merged = OmegaConf.merge(cfg, original, OmegaConf.from_dotlist(given))
    except Exception as error:  # a hand-edited config.yaml that no longer fits the schema
        raise checkpoint.RunFileError(
            f"{run_dir / checkpoint.CONFIG_NAME} does not fit ris-train's config ({checkpoint.error_line(error)})"
        ) from error
    merged.resume = str(run_dir)
    return merged, run_dir


def refuse_finished_run(cfg: DictConfig, run_dir: Path) -> None:
    """A new run (no ``resume=``) never writes over another run's checkpoint or summary (what is
    left of a run killed before its first checkpoint may be overwritten: nothing in it resumes)."""
    if cfg.resume:
        return
    found = [name for name in (checkpoint.CHECKPOINT_NAME, "summary.json") if (run_dir / name).exists()]
    if found:
        raise checkpoint.RunFileError(
            f"{run_dir} already holds a run ({', '.join(found)}): resume={run_dir} continues it, "
            "or choose another hydra.run.dir"
        )


EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_INTERRUPTED = 2, 3, 130
# True once Hydra has composed the config and called main (a plain dict: the joblib launcher
# pickles main by value, and a threading primitive would not pickle)
TASK = {"started": False}


@hydra.main(config_path="conf", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    """The ``ris-train`` Hydra app: train (or resume) one run, print its summary. Exit codes: 2
    bad input (a setting, a run file, a busy run directory), 3 training diverged, 130 Ctrl-C."""
    TASK["started"] = True
    matplotlib.use("Agg")  # files only, no display
    try:
        cfg, run_dir = resolve_resume(cfg)
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        with checkpoint.locked(run_dir):
            refuse_finished_run(cfg, run_dir)
            summary = train(cfg, run_dir)
    except ValueError as error:  # a bad setting or run file: say which, without a traceback
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    except TrainingDiverged as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_DIVERGED)
    except KeyboardInterrupt:
        sys.exit(EXIT_INTERRUPTED)
    print(json.dumps({k: summary[k] for k in ("algo", "aoi", "energy_per_slot", "upload_rate", "return")}, indent=2))
    print(f"run directory: {run_dir}")


def cli() -> None:
    """The ``ris-train`` command: `main`, with exit code 2 also when Hydra cannot compose the
    configuration (an unknown key, a value of the wrong type; Hydra's message says which)."""
    try:
        main()
    except SystemExit as stop:
        if stop.code == 1 and not TASK["started"]:
            sys.exit(EXIT_BAD_INPUT)
        raise


def eval_main(argv: list[str] | None = None) -> None:
    """``ris-eval <run dir or checkpoint>``: re-evaluate a trained policy with the run's protocol;
    writes summary.json, trajectory.png and convergence.png into ``<run dir>/eval``."""
    parser = argparse.ArgumentParser(description=eval_main.__doc__.splitlines()[0])
    parser.add_argument("path", help="a run directory or its checkpoint.pt")
    parser.add_argument("--episodes", type=int, default=None, help="evaluation episodes (default: the run's)")
    args = parser.parse_args(argv)
    matplotlib.use("Agg")  # files only, no display
    try:
        state = checkpoint.load(args.path)
        run_dir = checkpoint.find_checkpoint(args.path).parent
        cfg = checkpoint.load_config(run_dir)
        check_settings(cfg)
        system = SystemConfig.from_config(cfg.env)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    algo, trainer = cfg.algo, cfg.trainer
    env = RISUAVEnv(system, batch_size=(1,))
    agent = build_agent(algo, env, make_replay_buffer(1, 1, prioritized=False), anneal_frames=1)
    actor = TensorDict(state["best_actor"], batch_size=[])
    critic = TensorDict(state["best_critic"], batch_size=[])
    episodes = args.episodes or trainer.eval_episodes
    summary, rollout, eval_env = evaluate(greedy_policy(agent, actor, critic), system, episodes, trainer.eval_seed)
    summary = finish(run_dir / "eval", algo.name, summary, rollout, eval_env, state["history"])
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    cli()

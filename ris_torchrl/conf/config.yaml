# ris-train: train or evaluate one method on the RIS-UAV system.
#   ris-train algo=ipdqn                       the paper's AO-IPDQN, paper-scale run
#   ris-train algo=pdqn trainer=smoke          the whole pipeline in seconds
#   ris-train algo=greedy env.z_min=3e4        any SystemConfig field under env.*
#   ris-train resume=runs/ipdqn/2026-...       continue an interrupted run
defaults:
  - env: system          # the SystemConfig dataclass (every field, validated)
  - trainer: default      # before algo: an algo may choose its own budget (algo/hppo.yaml)
  - algo: ipdqn
  - logger: csv
  - _self_

seed: 0
device: cpu
threads: 1              # torch intra-op threads; 1 per run (benchmarks/threads.py: 2 threads gain 1.5x idle but lose 6x beside one busy process); null: torch's default
portable: false          # true: the same numbers on any x86-64 CPU with AVX2 (MKL and ATen pinned; command line only)
resume: null             # a run directory (or checkpoint file) to continue

hydra:
  help:
    app_name: ris-train
    template: |
      ris-train: train or evaluate one method on the RIS-assisted UAV system (WPT, TDMA, AoI).

        ris-train algo=ipdqn                      the paper's AO-IPDQN (about 4 minutes on one core)
        ris-train algo=hppo_candidates            the best learned method (beats Greedy; 8-12 minutes)
        ris-train algo=pdqn trainer=smoke         the whole pipeline in seconds
        ris-train algo=greedy env.z_min=3e4       any SystemConfig field under env.*
        ris-train resume=<run dir>                continue an interrupted run
        ris-train +experiment=generalize seed=0   one run with an experiment's settings
        ris-train -m +experiment=compare          the experiment's sweep (the same command continues it)

      == Options ==
        seed=0                   the run's seed
        device=cpu               torch device (cuda, cuda:1)
        threads=1                torch intra-op threads, 1 per run (null: torch's default)
        portable=true            the same numbers on any x86-64 CPU with AVX2 (on the command line)
        trainer=smoke            a budget preset: smoke (seconds), default, ppo, hppo (each algo picks its own);
                                 or trainer.generations=, trainer.eval_every=, trainer.progress=false
        launcher=serial          a sweep's launcher (local, serial, submitit_local, slurm) inside +experiment=,
                                 which sets local; +launcher=<name> for a -m sweep without an experiment
        +scenario=<name>         a named scenario (below), scenario=<name> inside an experiment
        logger=tensorboard       or wandb (csv by default)
        hydra.run.dir=<dir>      where the run's files go

      == Files ==
        a run: runs/<algo>/<date>_<time>/ (a sweep: multirun/<experiment>/<date>_<time>/<swept values>/)
          config.yaml, metrics.csv (a row per generation), checkpoint.pt, summary.json (the final
          evaluation), references.json (Greedy and Random there), convergence.png, trajectory.png
        ris-eval <run dir> [env.<field>=...]      the trained policy again, on any scenario (ris-eval --help)
        ris-report <sweep dir>                    a sweep's tables, tests and figures (ris-report --help)

      == Methods (algo=) ==
      ${ris_methods:}
      == Configuration groups (group=option) ==
      $APP_CONFIG_GROUPS

      ris-train --cfg job [overrides] prints the composed config; docs/getting-started.md lists
      every setting, docs/tutorials/reproduce.md the experiments. Powered by Hydra (--hydra-help).
  run:
    dir: runs/${algo.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:   # run directories of a sweep are named by the swept values only
        exclude_keys: [experiment, launcher, hydra.launcher.n_jobs, trainer.progress]

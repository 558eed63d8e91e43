hydra:
  run:
    dir: runs/${algo.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/runs/finetune_fixed
    subdir: seed${seed}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      seed: range(5)
  help:
    app_name: ris-train
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: "ris-train: train or evaluate one method on the RIS-assisted UAV system\
      \ (WPT, TDMA, AoI).\n\n  ris-train algo=ipdqn                      the paper's\
      \ AO-IPDQN (about 4 minutes on one core)\n  ris-train algo=hppo_candidates \
      \           the best learned method (beats Greedy; 8-12 minutes)\n  ris-train\
      \ algo=pdqn trainer=smoke         the whole pipeline in seconds\n  ris-train\
      \ algo=greedy env.z_min=3e4       any SystemConfig field under env.*\n  ris-train\
      \ resume=<run dir>                continue an interrupted run\n  ris-train +experiment=generalize\
      \ seed=0   one run with an experiment's settings\n  ris-train -m +experiment=compare\
      \          the experiment's sweep (the same command continues it)\n\n== Options\
      \ ==\n  seed=0                   the run's seed\n  device=cpu              \
      \ torch device (cuda, cuda:1)\n  threads=1                torch intra-op threads,\
      \ 1 per run (null: torch's default)\n  portable=true            the same numbers\
      \ on any x86-64 CPU with AVX2 (on the command line)\n  trainer=smoke       \
      \     a budget preset: smoke (seconds), default, ppo, hppo (each algo picks\
      \ its own);\n                           or trainer.generations=, trainer.eval_every=,\
      \ trainer.progress=false\n  launcher=serial          a sweep's launcher (local,\
      \ serial, submitit_local, slurm) inside +experiment=,\n                    \
      \       which sets local; +launcher=<name> for a -m sweep without an experiment\n\
      \  +scenario=<name>         a named scenario (below), scenario=<name> inside\
      \ an experiment\n  logger=tensorboard       or wandb (csv by default)\n  hydra.run.dir=<dir>\
      \      where the run's files go\n\n== Files ==\n  a run: runs/<algo>/<date>_<time>/\
      \ (a sweep: multirun/<experiment>/<date>_<time>/<swept values>/)\n    config.yaml,\
      \ metrics.csv (a row per generation), checkpoint.pt, summary.json (the final\n\
      \    evaluation), references.json (Greedy and Random there), convergence.png,\
      \ trajectory.png\n  ris-eval <run dir> [env.<field>=...]      the trained policy\
      \ again, on any scenario (ris-eval --help)\n  ris-report <sweep dir>       \
      \             a sweep's tables, tests and figures (ris-report --help)\n\n==\
      \ Methods (algo=) ==\n${ris_methods:}\n== Configuration groups (group=option)\
      \ ==\n$APP_CONFIG_GROUPS\n\nris-train --cfg job [overrides] prints the composed\
      \ config; docs/getting-started.md lists\nevery setting, docs/tutorials/reproduce.md\
      \ the experiments. Powered by Hydra (--hydra-help).\n"
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.launcher.n_jobs=2
    - hydra.sweep.subdir=seed${seed}
    - hydra.sweep.dir=/work/runs/finetune_fixed
    - hydra.mode=MULTIRUN
    task:
    - seed=2
    - +experiment=generalize
    - algo.init_from=/work/runs/eb/s$\{seed\}
    - trainer.generations=40
    - env.layout=varied
    - env.resample_ris=True
    - env.resample_ris_share=0.5
    - +test.shifted=[ris_elsewhere,clustered,mixed]
    - threads=1
    - trainer.progress=False
  job:
    name: train
    chdir: false
    override_dirname: +test.shifted=[ris_elsewhere,clustered,mixed],algo.init_from=/work/runs/eb/s$\{seed\},env.layout=varied,env.resample_ris=True,env.resample_ris_share=0.5,seed=2,threads=1,trainer.generations=40
    id: train_2
    num: 2
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - experiment
        - launcher
        - hydra.launcher.n_jobs
        - trainer.progress
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/runs
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: ris_torchrl.conf
      schema: pkg
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/runs/finetune_fixed/seed2
    choices:
      experiment: generalize
      launcher: local
      logger: csv
      algo: generalist
      trainer: ppo
      env: system
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: joblib
      hydra/output: default
  verbose: false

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
resume: null             # a run directory (or checkpoint file) to continue

hydra:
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

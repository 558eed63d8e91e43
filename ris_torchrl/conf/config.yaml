# ris-train: train or evaluate one method on the RIS-UAV system.
#   ris-train algo=ipdqn                       the paper's AO-IPDQN, paper-scale run
#   ris-train algo=pdqn trainer=smoke          the whole pipeline in seconds
#   ris-train algo=greedy env.z_min=3e4        any SystemConfig field under env.*
#   ris-train resume=runs/ipdqn/2026-...       continue an interrupted run
defaults:
  - env: system          # the SystemConfig dataclass (every field, validated)
  - algo: ipdqn
  - trainer: default
  - logger: csv
  - _self_

seed: 0
device: cpu
resume: null             # a run directory (or checkpoint file) to continue

hydra:
  run:
    dir: runs/${algo.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    chdir: false

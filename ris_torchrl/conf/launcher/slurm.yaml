# @package _global_
# Multirun on a SLURM cluster: one job per run through submitit (pip install "ris-torchrl[slurm]").
#   ris-train -m +experiment=compare launcher=slurm hydra.launcher.partition=<your partition>
defaults:
  - override /hydra/launcher: submitit_slurm
threads: 1
trainer:
  progress: false
hydra:
  launcher:
    timeout_min: 120
    cpus_per_task: 1
    mem_gb: 4
    array_parallelism: 64

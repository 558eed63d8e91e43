# @package _global_
# The cluster path on this machine: submitit's local executor, with the same task pickling, job
# arrays and log folders as launcher=slurm; try a cluster sweep here before submitting it.
#   ris-train -m +experiment=smoke/compare launcher=submitit_local
# Logs: <sweep dir>/.submitit/<job id>/ (stdout, stderr and the pickled task of each run).
defaults:
  - override /hydra/launcher: submitit_local
threads: 1
trainer:
  progress: false
hydra:
  launcher:
    timeout_min: 120
    cpus_per_task: 1

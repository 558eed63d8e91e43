# @package _global_
# Multirun on this machine: the joblib launcher runs n_jobs runs at once, one torch thread each.
#   ris-train -m +experiment=compare                      (both cores of a 2-core machine)
#   ris-train -m +experiment=compare hydra.launcher.n_jobs=8
defaults:
  - override /hydra/launcher: joblib
threads: 1
trainer:
  progress: false
hydra:
  launcher:
    n_jobs: 2

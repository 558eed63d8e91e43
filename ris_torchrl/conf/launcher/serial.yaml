# @package _global_
# Multirun one run after another in this process (Hydra's basic launcher): for debugging and tests.
#   ris-train -m +experiment=smoke/zmin launcher=serial
defaults:
  - override /hydra/launcher: basic
threads: 1
trainer:
  progress: false

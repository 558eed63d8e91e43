# @package _global_
# The greedy_parts experiment's whole pipeline in seconds: its four Greedy variants on the smoke budget.
defaults:
  - /experiment/greedy_parts
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/greedy_parts/${now:%Y-%m-%d_%H-%M-%S}

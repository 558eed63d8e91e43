# @package _global_
# The ablation experiment's whole pipeline in a minute: two rows, tiny budget.
defaults:
  - /experiment/ablation
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/ablation/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      ablation: none,absolute_moves
      seed: range(1)

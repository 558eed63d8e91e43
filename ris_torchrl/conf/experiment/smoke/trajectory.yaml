# @package _global_
# The trajectory experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/trajectory
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/trajectory/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.z_min: 3e3,3e5
      seed: range(1)
trainer:
  generations: 3
  eval_every: 2

# @package _global_
# The zmin experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/zmin
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/zmin/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: pdqn,fixed
      env.z_min: 1e4,1e5
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

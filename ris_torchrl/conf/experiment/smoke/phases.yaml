# @package _global_
# The phases experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/phases
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/phases/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.phase: off,optimal
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

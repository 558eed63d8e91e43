# @package _global_
# The convergence experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/convergence
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/convergence/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,pdqn
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

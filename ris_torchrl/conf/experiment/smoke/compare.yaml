# @package _global_
# The compare experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/compare
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/compare/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,pddpg,random
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

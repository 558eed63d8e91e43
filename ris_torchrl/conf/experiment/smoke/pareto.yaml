# @package _global_
# The pareto experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/pareto
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/pareto/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,fixed
      env.omega: 10,50
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

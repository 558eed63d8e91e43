# @package _global_
# The learning experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/learning
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/learning/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: dqn,greedy
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

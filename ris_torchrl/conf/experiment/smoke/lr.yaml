# @package _global_
# The lr experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/lr
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/lr/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo.actor_lr: 3e-5,3e-4
      algo.critic_lr: 3e-4
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

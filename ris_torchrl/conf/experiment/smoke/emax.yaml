# @package _global_
# The emax experiment's whole pipeline (launch, aggregate, plot) in a minute: a small grid, tiny budget.
defaults:
  - /experiment/emax
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/emax/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn_no_eh,random
      env.e_max: 1e-6,1e-5
      seed: range(2)
trainer:
  generations: 3
  eval_every: 2

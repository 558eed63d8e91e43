# @package _global_
# The specialists experiment's whole pipeline in a minute: two test layouts, tiny budget.
defaults:
  - /experiment/specialists
  - override /trainer: smoke
  - _self_
algo:
  minibatch_size: 32
  epochs: 1
hydra:
  sweep:
    dir: multirun/smoke/specialists/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.layout_seed: 1000,1001
      seed: range(1)

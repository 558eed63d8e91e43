# @package _global_
# The generalize experiment's whole pipeline in a minute: two seeds, tiny budget, a small test set.
defaults:
  - /experiment/generalize
  - override /trainer: smoke
  - _self_
test:
  layouts: 2
  scenarios: [default, devices20]
algo:
  minibatch_size: 32
  epochs: 1
hydra:
  sweep:
    dir: multirun/smoke/generalize/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      seed: range(2)

# @package _global_
# The gap_tuned experiment's whole pipeline in a minute: two test layouts, tiny budget, fresh networks
# (the full experiment starts from a trained run: algo.init_from).
defaults:
  - /experiment/gap_tuned
  - override /trainer: smoke
  - _self_
algo:
  minibatch_size: 32
  epochs: 1
trainer:
  references: [greedy]
hydra:
  sweep:
    dir: multirun/smoke/gap_tuned/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.layout_seed: 1000,1001
      seed: "0"

# @package _global_
# convergence: evaluation return, average AoI and energy against generation for the learning methods.
defaults:
  - /launcher: local
trainer:
  eval_every: 5
report:
  figures: [convergence]
  reference: {algo.name: ipdqn}
hydra:
  sweep:
    dir: multirun/convergence/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,gapdqn,pdqn,mpdqn,pddpg
      seed: range(5)

# @package _global_
# The scenarios experiment's whole pipeline in a minute: two scenarios, tiny budget, a short planner.
defaults:
  - /experiment/scenarios
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/scenarios/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      scenario: default,two_ris
      algo: hppo_candidates,greedy
      seed: range(1)

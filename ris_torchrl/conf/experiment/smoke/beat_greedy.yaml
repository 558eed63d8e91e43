# @package _global_
# The beat_greedy experiment's whole pipeline in a minute: a small grid, tiny budget.
defaults:
  - /experiment/beat_greedy
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/beat_greedy/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: hppo_candidates,greedy,random   # the planner is covered by tests/test_rollout.py
      seed: range(2)

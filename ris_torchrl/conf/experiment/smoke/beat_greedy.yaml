# @package _global_
# The beat_greedy experiment's whole pipeline in a minute: a small grid, tiny budget, a short planner.
defaults:
  - /experiment/beat_greedy
  - override /trainer: smoke
  - _self_
hydra:
  sweep:
    dir: multirun/smoke/beat_greedy/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: hppo_candidates,rollout,greedy
      seed: range(2)
algo:
  horizon: 3
  samples: 2

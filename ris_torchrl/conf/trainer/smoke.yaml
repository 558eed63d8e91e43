# @package _global_
# The whole pipeline in seconds, for tests and first contact: 3 generations of 24-slot episodes.
defaults:
  - default@trainer
  - _self_
trainer:
  generations: 3
  envs: 3
  updates_per_generation: 4
  batch_size: 32
  replay_capacity: 10000
  learning_starts: 64
  eval_every: 2
  eval_episodes: 2
  checkpoint_every: 2
env:
  n_slots: 24

# The whole pipeline in seconds: tests and first contact.
defaults:
  - default
  - _self_
generations: 3
envs: 3
updates_per_generation: 4
batch_size: 32
replay_capacity: 10000
learning_starts: 64
eval_every: 2
eval_episodes: 2
checkpoint_every: 2

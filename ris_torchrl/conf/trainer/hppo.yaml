# @package _global_
# The budget of hybrid PPO on the env's action (algo=hppo, the attention network): 50 generations of 512
# whole episodes, 12-16 minutes a run on a 2-core machine beside another run (docs/agents.md, "Hybrid PPO").
defaults:
  - ppo
  - _self_
trainer:
  generations: 50

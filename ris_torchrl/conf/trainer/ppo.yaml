# @package _global_
# The budget of hybrid PPO (algo=hppo*): 80 generations of 512 whole episodes each (one batch of the env), the run
# within 15 minutes on a 2-core machine beside another run (docs/agents.md, "Hybrid PPO").
defaults:
  - default@trainer
  - _self_
trainer:
  generations: 80
  envs: 512

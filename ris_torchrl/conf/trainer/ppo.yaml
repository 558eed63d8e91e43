# @package _global_
# The budget of PPO over Greedy's candidates (algo=hppo_candidates, generalist): 80 generations of 512 whole episodes
# each (one batch of the env); hppo_candidates within 15 minutes on a 2-core machine beside another run (docs/agents.md).
defaults:
  - default@trainer
  - _self_
trainer:
  generations: 80
  envs: 512

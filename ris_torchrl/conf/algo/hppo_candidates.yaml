# @package _global_
# PPO choosing among Greedy's candidate actions, started at Greedy (the best learner).
# Hybrid PPO choosing among Greedy's candidate actions (beyond the paper): Greedy's own, "fly as
# Greedy would toward device n, schedule n, charge the rest" for every n, Greedy's move with a
# whole-slot charge (ris_torchrl.policies.GreedyCandidates), with a logit prior on Greedy's action.
defaults:
  - hppo
  - override /trainer: ppo   # 80 generations: the MLP is cheaper
  - _self_
algo:
  name: hppo_candidates
  label: "PPO over Greedy's candidates"
  action: candidates
  greedy_prior: 2.0
  network: mlp              # the MLP over the flat observation and the candidates' features (one layout)
  obs_norm: false           # true gains about 110 in return on 3 seeds (docs/agents.md); beat_greedy's 5 seeds were run without it
  epochs: 8

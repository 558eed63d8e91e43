# @package _global_
# Hybrid PPO choosing among Greedy's candidate actions (beyond the paper): Greedy's own, "fly as
# Greedy would toward device n, schedule n, charge the rest" for every n, Greedy's move with a
# whole-slot charge (ris_torchrl.policies.GreedyCandidates), with a logit prior on Greedy's action.
defaults:
  - hppo
  - _self_
algo:
  name: hppo_candidates
  action: candidates
  greedy_prior: 2.0

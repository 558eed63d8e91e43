# @package _global_
# PPO choosing among Greedy's candidate actions, started at Greedy (the best learner).
# Hybrid PPO choosing among Greedy's candidate actions (beyond the paper): Greedy's own, "fly as
# Greedy would toward device n, schedule n, charge the rest" for every n, Greedy's move with a
# whole-slot charge (ris_torchrl.policies.GreedyCandidates), with a logit prior on Greedy's action.
defaults:
  - hppo
  - _self_
algo:
  name: hppo_candidates
  label: "PPO over Greedy's candidates"
  action: candidates
  greedy_prior: 2.0

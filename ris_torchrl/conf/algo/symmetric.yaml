# @package _global_
# A trained policy over Greedy's candidates in the 8 symmetric views of the area, log-probabilities averaged (test time).
# Test-time symmetry augmentation (beyond the paper; not a learner): the policy of the trained run
# algo.base (hppo_candidates or the generalist) scores Greedy's candidates in every view of the
# state under the area's symmetries (8 on a square), and the candidate of the best mean
# log-probability is taken (ris_torchrl.augmentation.SymmetricPolicy). A list of runs,
# algo.base=[<run dir>,<run dir>,...], is an ensemble: the mean over every run's views.
defaults:
  - /schema/symmetric@algo  # the settings' types and ranges (SymmetricSettings)
  - _self_
algo:
  name: symmetric
  method: ris_torchrl.augmentation.SymmetricPolicy
  label: symmetric views
  base: ???            # a trained run's directory (ris-train algo=symmetric algo.base=<run dir>), or a list of them
env:
  phase: ao

# @package _global_
# The paper's Fixed: a diagonal flight, round-robin schedule, fixed phases.
defaults:
  - /schema/method@algo   # name, method, label (MethodSettings)
  - _self_
algo:
  name: fixed
  method: ris_torchrl.policies.FixedPolicy
  label: Fixed
env:
  phase: fixed

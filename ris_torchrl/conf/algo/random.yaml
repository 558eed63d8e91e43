# @package _global_
# The paper's Random: uniform device, move and charging time, random phases.
defaults:
  - /schema/method@algo   # name, method, label (MethodSettings)
  - _self_
algo:
  name: random
  method: ris_torchrl.policies.RandomPolicy
  label: Random
env:
  phase: random

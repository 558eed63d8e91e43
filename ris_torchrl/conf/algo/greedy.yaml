# @package _global_
# Greedy: fly to where the oldest ready device can upload (beyond the paper).
defaults:
  - /schema/greedy@algo   # the settings' types and ranges (GreedySettings)
  - _self_
algo:
  name: greedy
  method: ris_torchrl.policies.GreedyPolicy
  label: Greedy
  ris_waypoint: true   # false: always fly toward the target device, never to its serving RIS
  schedule: ready      # ready: the oldest device that can upload after the move; target: the target itself
env:
  phase: ao

# @package _global_
# Greedy: fly to where the oldest ready device can upload, schedule, charge (beyond the paper).
algo:
  name: greedy
  kind: heuristic
  ris_waypoint: true   # false: always fly toward the target device, never to its serving RIS
  schedule: ready      # ready: the oldest device that can upload after the move; target: the target itself
env:
  phase: ao

# @package _global_
# Greedy: fly to where the oldest ready device can upload, schedule, charge (beyond the paper).
algo:
  name: greedy
  kind: heuristic
env:
  phase: ao

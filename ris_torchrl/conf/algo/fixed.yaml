# @package _global_
# Fixed: diagonal at the maximum-endurance speed, delta = 0.5 s, round-robin, phases pi/2 (the paper's Fixed).
algo:
  name: fixed
  kind: heuristic
env:
  phase: fixed

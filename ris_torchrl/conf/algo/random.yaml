# @package _global_
# Random: uniform device, move and charging time; random phases (the paper's Random).
algo:
  name: random
  kind: heuristic
env:
  phase: random

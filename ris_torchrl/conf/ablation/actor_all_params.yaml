# @package _global_
# Eq. (35) on every actor output: the gradient also moves the moves.
algo:
  name: ipdqn-actor-all-params
  actor_trains: all

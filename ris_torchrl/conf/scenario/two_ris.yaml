# @package _global_
# Two RISs on the diagonal instead of one at the centre (the one nearest the scheduled device serves).
scenario:
  name: two_ris
env:
  ris_positions: [[100.0, 300.0, 20.0], [300.0, 100.0, 20.0]]

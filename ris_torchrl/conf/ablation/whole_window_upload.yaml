# @package _global_
# An upload spends the whole window (t_d - delta) P_D, the specification's reading (deviation 13).
algo:
  name: ipdqn-whole-window-upload
env:
  energy_accounting: corrected

# @package _global_
# AO-IPDQN with energy harvesting off (delta = 0): the ablation of the paper's E_max figure.
defaults:
  - ipdqn@algo
  - _self_
algo:
  name: ipdqn_no_eh
env:
  harvesting: false

# @package _global_
# AO-IPDQN with energy harvesting off: the ablation of the E_max figure.
defaults:
  - ipdqn@algo
  - _self_
algo:
  name: ipdqn_no_eh
  label: AO-IPDQN without EH
env:
  harvesting: false

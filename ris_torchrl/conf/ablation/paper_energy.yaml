# @package _global_
# Eqs. (11) and (16) as printed: the upload spends nothing, the buffer is checked before charging.
algo:
  name: ipdqn-paper-energy
env:
  energy_accounting: paper

# @package _global_
# The state of Eq. (23) exactly: no device offsets in the observation (deviation 11).
algo:
  name: ipdqn-no-offsets
env:
  observe_offsets: false

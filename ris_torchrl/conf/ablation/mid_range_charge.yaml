# @package _global_
# The reference initialisation: the actor starts at mid-range parameters (charging time 0.5 s).
algo:
  name: ipdqn-mid-range-charge
  initial_delta: null

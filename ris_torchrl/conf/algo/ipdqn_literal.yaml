# @package _global_
# AO-IPDQN with every learning deviation switched back to the paper's choice.
# AO-IPDQN with every learning deviation switched back to the paper-literal / reference choice:
# absolute moves, whole-window upload energy, uniform random parameters when exploring with
# parameter noise 0.1, mid-range initial actor output, no reward shaping, the actor's gradient on
# every parameter (docs/agents.md).
defaults:
  - ipdqn@algo
  - _self_
algo:
  name: ipdqn_literal
  label: AO-IPDQN, paper-literal
  explore_params: uniform
  param_noise_std: 0.1
  initial_delta: null
  aoi_shaping: false
  actor_trains: all
env:
  move_frame: absolute
  energy_accounting: corrected

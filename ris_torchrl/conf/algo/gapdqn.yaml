# AO-GAPDQN: AO-IPDQN without prioritised replay.
defaults:
  - ipdqn
  - _self_
name: gapdqn
prioritized: false

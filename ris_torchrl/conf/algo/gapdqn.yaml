# AO-GAPDQN: AO-IPDQN without prioritised replay.
defaults:
  - ipdqn
  - _self_
name: gapdqn
label: AO-GAPDQN
prioritized: false

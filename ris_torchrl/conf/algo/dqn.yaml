# DQN over the scheduled device, rule-based move and charge (beyond the paper).
# DQN over the scheduled device (beyond the paper): TorchRL's DQNLoss; the move flies toward the
# scheduled device and the charging time follows Greedy's rule (TowardDeviceRule), uniform replay.
defaults:
  - ipdqn
  - _self_
name: dqn
label: DQN
kind: dqn
population: 0
prioritized: false

# AO-IPDQN with the multi-pass critic of MP-DQN (Bester et al. 2019).
defaults:
  - ipdqn
  - _self_
name: mpdqn
multipass: true

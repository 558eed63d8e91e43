# AO-IPDQN with the multi-pass critic of MP-DQN (Bester et al. 2019; beyond the paper).
defaults:
  - ipdqn
  - _self_
name: mpdqn
label: AO-IPDQN, MP-DQN critic
multipass: true

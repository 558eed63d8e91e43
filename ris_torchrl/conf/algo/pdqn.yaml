# AO-PDQN: P-DQN alone (Xiong et al. 2018), uniform replay.
defaults:
  - ipdqn
  - _self_
name: pdqn
label: AO-PDQN
population: 0
prioritized: false

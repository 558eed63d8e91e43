# AO-PDDPG: parameterised DDPG (Hausknecht & Stone 2016), uniform replay.
defaults:
  - ipdqn
  - _self_
name: pddpg
kind: pddpg
population: 0
prioritized: false

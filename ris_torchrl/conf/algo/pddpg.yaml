# AO-PDDPG: parameterised DDPG (Hausknecht & Stone 2016), uniform replay.
defaults:
  - ipdqn
  - _self_
name: pddpg
label: AO-PDDPG
kind: pddpg
population: 0
prioritized: false
actor_lr: 3.0e-4         # the actor picks the device too: at 3e-5 it learned only after generation 100 (46.4 AoI, 3 seeds; 3e-4: 40.1)

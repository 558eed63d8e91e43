# @package _global_
# learning: every learner at the default training budget (trainer/default.yaml) next to the
# heuristics, 3 seeds: evaluation AoI and energy with 95 % intervals, the learning curves.
#   ris-train -m +experiment=learning   then   ris-report multirun/learning/<time>
# Ablations of AO-IPDQN, each its own sweep reported on its own (their algo.name is ipdqn):
#   ris-train -m +experiment=learning algo=ipdqn algo.actor_lr=0          (the actor frozen)
#   ris-train -m +experiment=learning algo=ipdqn algo.actor_trains=all    (Eq. 35 on every parameter)
defaults:
  - /launcher: local
report:
  figures: [bars, convergence]
  x: algo.name
  reference: {algo.name: ipdqn}
hydra:
  sweep:
    dir: multirun/learning/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,gapdqn,pdqn,mpdqn,dqn,pddpg,random,fixed,greedy
      seed: range(3)

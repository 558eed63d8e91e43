# @package _global_
# learning: every learner at the default training budget (trainer/default.yaml) next to the
# heuristics, 3 seeds: evaluation AoI and energy with 95 % intervals, the learning curves.
#   ris-train -m +experiment=learning   then   ris-report multirun/learning/<time>
# The frozen-actor ablation of AO-IPDQN (its own sweep, reported on its own: its algo.name is ipdqn):
#   ris-train -m +experiment=learning algo=ipdqn algo.actor_lr=0
defaults:
  - /launcher: local
report:
  figures: [bars, convergence]
  x: algo.name
hydra:
  sweep:
    dir: multirun/learning/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,gapdqn,pdqn,mpdqn,dqn,pddpg,random,fixed,greedy
      seed: range(3)

# @package _global_
# compare: average AoI and UAV energy per slot of every method on the default scenario
# (the paper's figure of the methods' objective values), and the learners' convergence.
#   ris-train -m +experiment=compare   then   ris-report multirun/compare/<time>
defaults:
  - /launcher: local
report:
  figures: [bars, convergence]
  x: algo.name
  reference: {algo.name: ipdqn}             # tests.md: each method against AO-IPDQN
hydra:
  sweep:
    dir: multirun/compare/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,gapdqn,pdqn,mpdqn,pddpg,dqn,random,fixed,greedy
      seed: range(5)

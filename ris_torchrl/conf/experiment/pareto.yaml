# @package _global_
# pareto (beyond the paper): AO-IPDQN over the energy weight omega (J): the front of average AoI
# against UAV energy, with the heuristics' points (which do not depend on omega).
defaults:
  - /launcher: local
report:
  figures: [pareto]
  x: env.omega
  reference: {algo.name: greedy}             # at each omega
hydra:
  sweep:
    dir: multirun/pareto/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,random,fixed,greedy
      env.omega: 5,10,20,50,100
      seed: range(5)

# @package _global_
# phases (beyond the paper): what the RIS and its optimiser are worth under the same Greedy policy:
# no RIS, fixed, random, AO-RIS and the exact discrete optimum.
defaults:
  - /launcher: local
report:
  figures: [bars]
  x: env.phase
  reference: {env.phase: ao}                 # each phase controller against AO-RIS
hydra:
  sweep:
    dir: multirun/phases/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: greedy
      env.phase: off,fixed,random,ao,optimal
      seed: range(5)

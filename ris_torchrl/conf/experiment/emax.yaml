# @package _global_
# emax: the methods, and AO-IPDQN without energy harvesting, over the device buffer E_max (J).
defaults:
  - /launcher: local
report:
  figures: [sweep]
  x: env.e_max
  xlabel: "E_max (J)"
  logx: true
  reference: {algo.name: ipdqn}                # at each E_max
hydra:
  sweep:
    dir: multirun/emax/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,ipdqn_no_eh,pddpg,random,fixed,greedy
      env.e_max: 5e-7,1e-6,2e-6,5e-6,1e-5
      seed: range(5)

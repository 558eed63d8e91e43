# @package _global_
# zmin: the methods over the upload threshold Z_min (bit); the range of the calibration table.
defaults:
  - /launcher: local
report:
  figures: [sweep]
  x: env.z_min
  xlabel: "Z_min (bit)"
  logx: true
  reference: {algo.name: ipdqn}                # at each Z_min
hydra:
  sweep:
    dir: multirun/zmin/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ipdqn,pdqn,pddpg,random,fixed,greedy
      env.z_min: 3e3,1e4,3e4,1e5,3e5
      seed: range(5)

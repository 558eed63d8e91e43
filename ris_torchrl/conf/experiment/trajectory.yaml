# @package _global_
# trajectory: AO-IPDQN's evaluation path from the same start (env.uav_start) for low, middle and high Z_min.
defaults:
  - /launcher: local
  - override /algo: ipdqn
report:
  figures: [trajectory]
  x: env.z_min
  xlabel: "Z_min (bit)"
hydra:
  sweep:
    dir: multirun/trajectory/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.z_min: 3e3,3e4,3e5
      seed: range(5)

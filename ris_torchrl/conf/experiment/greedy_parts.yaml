# @package _global_
# greedy_parts (beyond the paper): what Greedy's lead over the learners is made of. Greedy with its
# two parts switched off, alone and together: the RIS waypoint (algo.ris_waypoint=false: always fly
# toward the target device) and uploading from another device on the way (algo.schedule=target:
# schedule the device it flies to, the learners' structure). Deterministic: one seed.
#   ris-train -m +experiment=greedy_parts   then   ris-report multirun/greedy_parts/<time>
defaults:
  - /launcher: local
report:
  figures: [bars]
  series: algo.ris_waypoint
  x: algo.schedule
hydra:
  sweep:
    dir: multirun/greedy_parts/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: greedy
      algo.ris_waypoint: true,false
      algo.schedule: ready,target
      seed: 0

# @package _global_
# gap_tuned (beyond the paper): the transductive reference of the gap table. A trained generalist
# (algo.init_from, a run directory of +experiment=gap or generalize) trained further on one held-out
# layout of the test set, for each of the 20: its training episodes on that layout (the run's own
# noise), the returned generation chosen on that layout's validation episodes, then evaluated on the
# layout's test episodes. It trains on the layout it is judged on: a reference for the gap table
# (the level a policy reaches given minutes on the instance), not a method that generalises.
#   ris-train -m +experiment=gap_tuned 'algo.init_from="<run dir>"'    20 runs, one a layout (without
#                                                                      algo.init_from: from fresh networks)
#   ris-report multirun/gap/<a> [more sweeps] multirun/gap_tuned/<b> --out docs/results/gap
defaults:
  - gap
  - _self_
env:
  resample_layout: false   # the one layout of env.layout_seed
trainer:
  generations: 20
  eval_every: 5
test:
  layouts: 1               # only the layout trained on
  first_layout: ${env.layout_seed}
  scenarios: []
hydra:
  sweep:
    dir: multirun/gap_tuned/${now:%Y-%m-%d_%H-%M-%S}
    subdir: layout${env.layout_seed}   # not the override names: algo.init_from is a path
  sweeper:
    params:
      env.layout_seed: range(1000,1020)
      seed: "0"

# @package _global_
# specialists (beyond the paper): PPO over Greedy's candidates (the MLP policy of one fixed layout)
# trained on each of the first test layouts of +experiment=generalize, the level a policy reaches
# when it may train on the layout it is judged on.
#   ris-train -m +experiment=specialists   then   ris-report multirun/generalize/<a> multirun/specialists/<b>
defaults:
  - /launcher: local
  - override /algo: hppo_candidates
report:
  figures: [heldout]
hydra:
  sweep:
    dir: multirun/specialists/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.layout_seed: 1000,1001,1002
      seed: range(1)

# @package _global_
# generalize (beyond the paper): one policy for every layout. The generalist (conf/algo/generalist.yaml:
# attention over Greedy's candidates, a new random layout every training episode) over 5 seeds; at
# each run's end its returned policy and Greedy and Random are evaluated zero-shot on the test set:
# 20 held-out 10-device layouts (env.layout_seed 1000-1019, never drawn in training nor used for
# selection) and every scenario of the suite (test.json; ris-report's heldout table and figure).
#   ris-train -m +experiment=generalize          then   ris-report multirun/generalize/<time>
#   ris-train +experiment=generalize seed=0      one generalist with these settings; ris-eval takes its run directory
# Specialists trained on some test layouts, for the same table: +experiment=specialists.
defaults:
  - /launcher: local
  - override /algo: generalist
test:
  layouts: 20              # held-out fixed layouts env.layout_seed = first_layout, first_layout + 1, ...
  first_layout: 1000
  scenarios: [default, devices20, layout1, two_ris, tight_emax]
report:
  figures: [heldout]
hydra:
  sweep:
    dir: multirun/generalize/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      seed: range(5)

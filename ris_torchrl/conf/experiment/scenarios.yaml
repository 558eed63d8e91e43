# @package _global_
# scenarios (beyond the paper): a public suite of five scenarios (conf/scenario/*.yaml) with Greedy,
# the rollout planner and the best learned method at their defaults, none tuned per scenario.
#   ris-train -m +experiment=scenarios   then   ris-report multirun/scenarios/<time>
# One scenario alone:   ris-train +experiment=scenarios scenario=two_ris algo=greedy
defaults:
  - /launcher: local
  - /scenario: default
report:
  figures: [bars]
  x: scenario.name
  reference: {algo.name: greedy}          # on each scenario
hydra:
  sweep:
    dir: multirun/scenarios/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      scenario: default,devices20,layout1,two_ris,tight_emax
      algo: hppo_candidates,rollout,greedy
      seed: range(3)

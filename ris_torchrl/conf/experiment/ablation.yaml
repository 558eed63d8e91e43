# @package _global_
# ablation (beyond the paper): AO-IPDQN with each of our deviations switched back to the
# paper-literal or reference choice, one at a time (conf/ablation/*.yaml), at the default budget.
#   ris-train -m +experiment=ablation   then   ris-report multirun/ablation/<time>
# One row alone:   ris-train +experiment=ablation ablation=no_shaping
defaults:
  - /launcher: local
  - /ablation: none
  - override /algo: ipdqn
report:
  figures: [bars, convergence]
  x: algo.name
  reference: {algo.name: ipdqn}            # tests.md: each ablation against AO-IPDQN as shipped
hydra:
  sweep:
    dir: multirun/ablation/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      ablation: none,absolute_moves,whole_window_upload,paper_energy,uniform_exploration,mid_range_charge,no_shaping,actor_all_params,no_offsets,corner_starts
      seed: range(5)

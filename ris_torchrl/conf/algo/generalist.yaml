# @package _global_
# PPO over Greedy's candidates with attention over the devices, trained on random layouts: any layout and device count.
# One policy for every layout (beyond the paper): PPO over Greedy's candidate actions with the
# attention network over per-device tokens (algo.network=attention), trained on a new random
# device layout every episode from random starts; validation and evaluation episodes draw their
# own layouts (trainer.validation_seed, trainer.eval_seed). Runs on any layout and device count:
# ris-eval <run dir> env.resample_layout=false env.layout_seed=1000 (docs/agents.md, "The generalist").
defaults:
  - hppo_candidates
  - _self_
algo:
  name: generalist
  label: PPO generalist (attention, random layouts)
  network: attention
  epochs: 2                 # a quarter of hppo_candidates': the per-token networks cost about 3x the MLP's per sample (4: 0.8 % more held-out return, 1.7x the time; docs/agents.md)
  value_dim: 64             # the value's width (16: it stayed at Greedy's level on the random layouts, docs/agents.md)
  obs_norm: true            # Greedy's level passed by generation 10 instead of 30 on the screening run (docs/agents.md)
env:
  resample_layout: true

# @package _global_
# Rollout planner over Greedy's candidates; simulates at decision time (not a learner).
# Rollout planner (beyond the paper; not a learner: it simulates at decision time): at every slot,
# each of Greedy's candidate actions followed by Greedy for `horizon` slots, `samples` times on
# common random numbers, the best mean score taken (ris_torchrl.policies.RolloutPolicy).
defaults:
  - /schema/rollout@algo  # the settings' types and ranges (RolloutSettings)
  - _self_
algo:
  name: rollout
  method: ris_torchrl.policies.RolloutPolicy
  label: rollout planner
  horizon: 20          # slots simulated per candidate (the candidate's and horizon - 1 of Greedy's)
  samples: 16          # simulations per candidate
  score: reward        # reward: the env's reward summed; aoi: minus the mean AoI summed
env:
  phase: ao

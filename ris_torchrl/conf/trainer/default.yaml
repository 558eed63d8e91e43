# The default run: 150 generations (3.5-3.7 min for ipdqn, one thread, another run beside it, 2026-12-14;
# 300 generations gained 0.7 AoI on average over 3 seeds, within the intervals: docs/results.md).
defaults:
  - /schema/trainer@_here_   # the settings' types and ranges (ReplayTrainerSettings: the keys of every learner and of the replay learners)
  - _self_
generations: 150         # episodes of the population (E_p of Algorithm 1)
envs: 11                 # episodes per generation for methods without a population (= psi + 1)
updates_per_generation: 100
batch_size: 128          # paper
replay_capacity: 1000000 # paper
learning_starts: 1320    # transitions before the first update
explore_fraction: 0.5    # fraction of the generations over which epsilon anneals
exploring_starts: true   # training episodes start anywhere in the area; evaluation uses env.uav_start
eval_every: 10           # generations between evaluations of the best actor
eval_episodes: 16
eval_seed: 12345          # evaluation episodes (the reported figures)
validation_seed: 54321    # validation episodes: the run returns the actor best on these
checkpoint_every: 10
progress: true
references: [greedy, random]  # drawn on convergence.png and printed beside the run's result (ris-train algo=<name> on this scenario); [] for none

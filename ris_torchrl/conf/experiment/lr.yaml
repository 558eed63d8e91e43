# @package _global_
# lr: AO-IPDQN's convergence for a grid of actor and critic learning rates around the paper's best (3e-5, 3e-4).
defaults:
  - /launcher: local
  - override /algo: ipdqn
report:
  figures: [convergence]
  series: [algo.actor_lr, algo.critic_lr]
  reference: {algo.actor_lr: 3e-5, algo.critic_lr: 3e-4}   # the paper's rates
hydra:
  sweep:
    dir: multirun/lr/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo.actor_lr: 3e-6,3e-5,3e-4
      algo.critic_lr: 3e-5,3e-4,3e-3
      seed: range(5)

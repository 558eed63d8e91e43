# @package _global_
# beat_greedy (beyond the paper): the README's table. The methods against Greedy on the default
# scenario: hybrid PPO over Greedy's candidate actions, hybrid PPO on the env's own action, the
# rollout planner (simulates at decision time), the paper's AO-IPDQN, DQN over the scheduled
# device, Greedy and Random; each learner at its own budget (hppo_candidates: trainer/ppo.yaml, 8-12
# minutes a run; hppo: trainer/hppo.yaml, 12-16).
#   ris-train -m +experiment=beat_greedy   then   ris-report multirun/beat_greedy/<time>
defaults:
  - /launcher: local
report:
  figures: [bars, pareto, convergence]
  x: env.omega
  logy: true           # pareto: Random far above the others
  reference: {algo.name: greedy}
hydra:
  sweep:
    dir: multirun/beat_greedy/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: hppo_candidates,hppo,rollout,ipdqn,dqn,greedy,random
      seed: range(5)

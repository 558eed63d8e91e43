"""The words the figures and printouts use: a config path as its quantity, a method by its name
in the tables (no torch, no matplotlib: ``ris-train``'s printout and the report share them)."""

AXIS_WORDS = {
    "algo.name": "method",
    "scenario.name": "scenario",
    "ablation.name": "deviation switched back",
    "env.omega": "energy weight omega (J)",
    "env.z_min": "data per upload Z_min (bit)",
    "env.e_max": "device energy buffer E_max (J)",
    "env.phase": "RIS phase controller",
    "algo.actor_lr": "actor learning rate",
    "algo.critic_lr": "critic learning rate",
}
METHOD_NAMES = {
    "ipdqn": "AO-IPDQN",
    "gapdqn": "AO-GAPDQN",
    "pdqn": "AO-PDQN",
    "pddpg": "AO-PDDPG",
    "mpdqn": "AO-IPDQN, MP-DQN critic",
    "dqn": "DQN",
    "ipdqn_no_eh": "AO-IPDQN without EH",
    "ipdqn_literal": "AO-IPDQN, paper-literal",
    "hppo": "hybrid PPO",
    "hppo_candidates": "PPO over Greedy's candidates",
    "generalist": "PPO generalist (attention, random layouts)",
    "random": "Random",
    "fixed": "Fixed",
    "greedy": "Greedy",
    "rollout": "rollout planner",
}

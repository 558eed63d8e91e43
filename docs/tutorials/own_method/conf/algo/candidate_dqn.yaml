# DQN over Greedy's candidate actions: TorchRL's DQNLoss on the CandidateActions env (your own method).
name: candidate_dqn
method: candidate_dqn.CandidateDQN   # module.Class, importable (PYTHONPATH)
label: DQN over Greedy's candidates    # its name in tables and figures
hidden_sizes: [128, 128]
lr: 1.0e-3
gamma: 0.9
tau: 0.01
eps_end: 0.05
reward_scale: 0.01
aoi_shaping: true

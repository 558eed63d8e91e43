# @package _global_
# P-DQN's exploration: a random action redraws every parameter uniformly, Gaussian parameter noise 0.1.
algo:
  name: ipdqn-uniform-exploration
  explore_params: uniform
  param_noise_std: 0.1

# @package _global_
# Hybrid PPO on the env's action: categorical device, bounded Gaussian parameters (beyond the paper).
# Hybrid PPO (beyond the paper): a categorical device and tanh-bounded Gaussian parameters from one
# policy network (H-PPO), TorchRL's ClipPPOLoss with the unused blocks masked, GAE, a Collector over
# `trainer.envs` whole episodes per generation (docs/agents.md, "Hybrid PPO").
defaults:
  - /schema/ppo@algo            # the settings' types and ranges (HybridPPOSettings)
  - override /trainer: hppo  # its own budget (trainer=smoke on the command line still wins)
algo:
  name: hppo
  method: ris_torchrl.loops.HybridPPOMethod
  label: hybrid PPO
  action: hybrid            # hybrid: the env's (device, move, charge); candidates: one of Greedy's candidate actions
  greedy_prior: 0.0         # candidates: fixed logit bias on Greedy's own action (0: none)
  train_phase: optimal      # phase controller in training (null: env.phase); evaluation uses env.phase
  network: attention        # attention: per-device tokens (any layout, any device count; a RISUAVEnv); mlp: tanh MLPs over the flat observation (one layout, one device count; any hybrid env)
  hidden_sizes: [128, 128]  # mlp
  obs_norm: true            # inputs (flat, or per token feature) standardised by their running mean and std (TorchRL's ObservationNorm), updated after each generation
  train_devices: null       # attention over candidates, resampled layouts: [a, b], each generation's training episodes on a device count drawn uniformly from a..b (null: env.n_devices)
  embed_dim: 16             # attention: token width
  heads: 2                  # attention: heads per layer (divides embed_dim)
  attention_layers: 1       # attention: self-attention blocks
  value_dim: 64             # attention: width of the value's per-token and output layers (Deep Sets over the policy's tokens, no attention)
  value_layers: 2           # attention: the value's per-token layers
  init_std: 0.5             # initial std of the Gaussian before the tanh squashing
  lr: 6.0e-4
  anneal_lr: true           # linearly to zero over trainer.generations
  epochs: 4                 # passes over each generation's data (the per-token networks cost about 3x the MLP's per sample)
  minibatch_size: 4096
  clip_epsilon: 0.2
  entropy_coeff: 0.01       # the device's (or candidate's) categorical
  param_entropy_coeff: 0.0  # the chosen block's Gaussian
  critic_coeff: 0.5
  grad_clip: 0.5
  gamma: 0.99
  lmbda: 0.95
  reward_scale: 0.01        # rewards enter the loss scaled (fitness is not)
  aoi_shaping: true         # potential-based shaping (loops.learning_reward)
  init_from: null           # a trained run's directory (same network): start from the networks it returned (fine-tuning); null: fresh networks

env:
  x_max: 400.0
  y_max: 400.0
  n_devices: 10
  layout: varied
  clusters: 3
  cluster_spread: 30.0
  layout_seed: 0
  resample_layout: true
  device_positions: null
  n_slots: 120
  t_d: 1.0
  h_u: 15.0
  uav_start:
  - 0.0
  - 0.0
  random_start: false
  a_max: 20.0
  move_frame: toward
  observe_offsets: true
  m_r: 8
  m_c: 8
  spacing: 0.5
  ris_positions:
  - - 200.0
    - 200.0
    - 20.0
  resample_ris: true
  resample_ris_share: 0.5
  one_ris_share: 0.0
  bits: 2
  phase: ao
  ao_iters: 5
  f_c: 2000000000.0
  k1: 3.5
  k2: 2.0
  k3: 2.2
  r_ud: 1.0
  r_rd: 1.0
  alpha_0: 0.001
  p_u: 1.0
  p_d: 1.0e-06
  sigma2: 1.0e-13
  bandwidth: 1000000.0
  eta: 0.7
  harvest: linear
  harvest_saturation: 2.0e-06
  harvest_steepness: 1500000.0
  harvest_midpoint: 1.0e-06
  harvesting: true
  e_max: 2.0e-06
  e_init: 1.0
  z_min: 10000.0
  energy_accounting: packet
  p_s: 79.85
  p_m: 88.63
  u_r: 120.0
  v_h: 4.03
  d0: 0.6
  rho: 1.225
  z: 0.05
  g: 0.503
  aoi_reward: mean
  omega: 20.0
  r1: -10.0
trainer:
  generations: 40
  envs: 512
  exploring_starts: true
  eval_every: 10
  eval_episodes: 16
  eval_seed: 12345
  validation_seed: 54321
  checkpoint_every: 10
  progress: false
  references:
  - greedy
  - random
  updates_per_generation: 100
  batch_size: 128
  replay_capacity: 1000000
  learning_starts: 1320
  explore_fraction: 0.5
algo:
  name: generalist
  method: ris_torchrl.loops.HybridPPOMethod
  label: PPO generalist (attention, random layouts)
  action: candidates
  greedy_prior: 2.0
  train_phase: optimal
  network: attention
  hidden_sizes:
  - 128
  - 128
  obs_norm: true
  train_devices: null
  embed_dim: 16
  heads: 2
  attention_layers: 1
  value_dim: 64
  value_layers: 2
  init_std: 0.5
  lr: 0.0006
  anneal_lr: true
  epochs: 2
  minibatch_size: 4096
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  param_entropy_coeff: 0.0
  critic_coeff: 0.5
  grad_clip: 0.5
  gamma: 0.99
  lmbda: 0.95
  reward_scale: 0.01
  aoi_shaping: true
  init_from: /work/runs/eb/s2
logger:
  backend: csv
  project: ris-torchrl
seed: 2
device: cpu
threads: 1
portable: false
resume: null
test:
  layouts: 20
  first_layout: 1000
  scenarios:
  - default
  - devices20
  - layout1
  - two_ris
  - tight_emax
  shifted:
  - ris_elsewhere
  - clustered
  - mixed
report:
  figures:
  - heldout

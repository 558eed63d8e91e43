# AO-IPDQN, the paper's method: P-DQN + prioritised replay + a GA population of actors.
defaults:
  - /schema/offpolicy@_here_   # the settings' types and ranges (OffPolicySettings)
  - _self_
name: ipdqn
method: ris_torchrl.loops.OffPolicyMethod
label: AO-IPDQN
kind: pdqn               # pdqn | pddpg | dqn: the critic (and the actor) of OffPolicyMethod
population: 10           # psi; 0 = no GA
prioritized: true
multipass: false
actor_lr: 3.0e-5         # the paper's best (our lr sweep: 3e-4 a little better, docs/results.md)
critic_lr: 3.0e-4
hidden_sizes: [400, 200]
gamma: 0.9                # the P-DQN reference value; 0.99 learned nothing in 40 generations (docs/agents.md)
n_steps: 1               # transitions over n slots (TorchRL's MultiStep); 1: the one-step TD target of Eq. (34)
reward_scale: 0.01         # rewards enter the replay buffer scaled (fitness is not)
aoi_shaping: true          # potential-based shaping with Phi = -mean AoI / (1 - gamma) (loops.learning_reward)
tau: 0.01                # soft target update (Eqs. 36-37)
alpha: 0.6               # PER prioritisation (Eq. 31)
beta: 0.4                # PER importance sampling, annealed to 1 (Eq. 33)
eps_init: 1.0            # epsilon-greedy (Algorithm 2), annealed over trainer.explore_fraction
eps_end: 0.05
param_noise_std: 0.0      # Gaussian noise on the actor's parameters (fraction of the half range)
explore_params: actor     # random actions: redraw the device only (actor) or also the parameters (uniform, P-DQN's)
initial_delta: 0.9        # the actor's initial charging time, s (null: mid-range, the reference init)
population_init_std: 0.1  # output-layer init of the GA individuals (diverse behaviours)
mutation_rate: 0.9
mutation_scale: 0.1
mutation_fraction: 0.1
grad_clip: 10.0
inverting_gradients: true
actor_trains: charge      # the actor's gradient moves the charging times only (all: every parameter, Eq. 35 as printed)
actor_blocks: all         # all: the actor ascends sum_k Q_k (Eq. 35); taken: Q of the stored device, its block only

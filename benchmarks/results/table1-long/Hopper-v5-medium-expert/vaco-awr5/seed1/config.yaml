run:
  algo: vaco
  dataset: datasets/Hopper-v5-medium-expert.hdf5
  seeds:
  - 1
  steps: 200000
  chunk: 1000
  eval_every: 20000
  eval_episodes: 10
  final_eval_episodes: 50
  env: null
  ref_min: null
  ref_max: null
  options:
    normalize_states: true
    outer_states: weighted
    action_term: 0.0
    meta_use_advantage: true
    meta_prior: awr
    meta_prior_max: 5.0
    weight_ratio: 20.0
    policy_lr_schedule: cosine
  tensorboard: false
  tensorboard_dir: null
  parallel: vmap
algorithm:
  batch_size: 256
  hidden: 256
  n_layers: 3
  discount: 0.99
  lr: 0.0003
  adam_eps: 1.0e-05
  weight_decay: 1.0e-06
  tau: 0.005
  normalize_states: true
  reward_mode: auto
  pixel_features: 50
  pixel_filters: 32
  pixel_shift: 4
  policy_lr_schedule: cosine
  expectile: 0.7
  meta_lr: 3.0e-05
  meta_adam_eps: 1.0e-12
  virtual_lr: 0.0003
  noise_max: 1.0
  noise_schedule: linear
  outer_q_normalize: true
  normalize_weights: true
  meta_output: bounded
  weight_ratio: 20.0
  meta_center_logits: false
  meta_center_by: mean
  meta_q_input: standardized
  meta_use_state: true
  meta_use_action: true
  meta_use_q: true
  hypergradient: autodiff
  meta_every: 1
  meta_steps: 1
  meta_signal: paper
  outer_states: weighted
  action_term: 0.0
  meta_entropy: 0.0
  action_advantage: first-order
  state_term: policy
  meta_use_advantage: true
  meta_use_policy_advantage: false
  meta_prior: awr
  meta_prior_beta: 3.0
  meta_prior_max: 5.0
  schedule: two-phase
  value_steps: 0
domain:
  name: locomotion
  eval_episodes: 10
  algorithm_defaults_applied: {}
  conventions:
    name: locomotion
    obs_keys: null
    terminals_from_reward: false
    episodes_end_at_terminals: true
    eval_env_kwargs: {}
    eval_max_steps: null
    algo_defaults:
      normalize_states: true
    family_defaults:
      vaco:
        outer_states: weighted
        action_term: 0.0
        meta_use_advantage: true
        meta_prior: awr
        meta_prior_max: 5.0
        policy_lr_schedule: cosine
    eval_episodes: 10
    paper_seeds: 5
    success: none

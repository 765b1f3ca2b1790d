run:
  algo: bc-awr
  dataset: datasets/Hopper-v5-medium-expert.hdf5
  seeds:
  - 1
  steps: 100000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  env: null
  ref_min: null
  ref_max: null
  options:
    normalize_states: true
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
  weighting: awr
  beta: 3.0
  max_weight: 100.0
  weight_ratio: 0.0
  state_scale: 2.0
  advantage_scale: 1.0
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
        policy_lr_schedule: cosine
    eval_episodes: 10
    paper_seeds: 5
    success: none

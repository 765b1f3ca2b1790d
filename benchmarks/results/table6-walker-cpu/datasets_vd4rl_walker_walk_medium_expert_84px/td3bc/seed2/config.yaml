run:
  algo: td3bc
  dataset: datasets/vd4rl/walker_walk/medium_expert/84px
  seeds:
  - 2
  steps: 300
  chunk: 25
  eval_every: 0
  eval_episodes: 5
  final_eval_episodes: null
  env: null
  ref_min: null
  ref_max: null
  options:
    batch_size: 32
  tensorboard: false
  tensorboard_dir: null
  parallel: vmap
algorithm:
  batch_size: 32
  hidden: 256
  n_layers: 3
  discount: 0.99
  lr: 0.0003
  adam_eps: 1.0e-05
  weight_decay: 1.0e-06
  tau: 0.005
  normalize_states: true
  reward_mode: none
  pixel_features: 50
  pixel_filters: 32
  pixel_shift: 4
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
  alpha: 2.5
domain:
  name: generic
  eval_episodes: 5
  algorithm_defaults_applied: {}
  conventions:
    name: generic
    obs_keys: null
    terminals_from_reward: false
    episodes_end_at_terminals: true
    eval_env_kwargs: {}
    eval_max_steps: null
    algo_defaults: {}
    eval_episodes: 10
    paper_seeds: 5
    success: none

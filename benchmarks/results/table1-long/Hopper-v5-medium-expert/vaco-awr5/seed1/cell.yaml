sweep: table1-long
label: vaco-awr5
algo: vaco
dataset: datasets/Hopper-v5-medium-expert.hdf5
dataset_name: Hopper-v5-medium-expert
seed: 1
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

sweep: table1-normalized
label: vaco-csharp
algo: vaco
dataset: datasets/Walker2d-v5-medium-expert.hdf5
dataset_name: Walker2d-v5-medium-expert
seed: 4
run:
  algo: vaco
  dataset: datasets/Walker2d-v5-medium-expert.hdf5
  seeds:
  - 4
  steps: 50000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  env: null
  ref_min: null
  ref_max: null
  options:
    normalize_states: true
    outer_states: weighted
    state_term: critic
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 1000.0
    meta_center_logits: true
    policy_lr_schedule: cosine
  tensorboard: false
  tensorboard_dir: null
  parallel: vmap

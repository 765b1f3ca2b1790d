sweep: table1-weights
label: sa-g4-b2-r1000
algo: bc-state-adv
dataset: datasets/Walker2d-v5-medium-expert.hdf5
dataset_name: Walker2d-v5-medium-expert
seed: 0
run:
  algo: bc-state-adv
  dataset: datasets/Walker2d-v5-medium-expert.hdf5
  seeds:
  - 0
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
    policy_lr_schedule: cosine
    state_scale: 4.0
    advantage_scale: 2.0
    weight_ratio: 1000.0
  tensorboard: false
  tensorboard_dir: null
  parallel: vmap

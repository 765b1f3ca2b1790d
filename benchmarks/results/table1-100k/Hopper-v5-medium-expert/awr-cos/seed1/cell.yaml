sweep: table1-100k
label: awr-cos
algo: bc-awr
dataset: datasets/Hopper-v5-medium-expert.hdf5
dataset_name: Hopper-v5-medium-expert
seed: 1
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

sweep: table6-walker-cpu
label: vaco
algo: vaco
dataset: datasets/vd4rl/walker_walk/medium_expert/84px
dataset_name: datasets_vd4rl_walker_walk_medium_expert_84px
seed: 2
run:
  algo: vaco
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

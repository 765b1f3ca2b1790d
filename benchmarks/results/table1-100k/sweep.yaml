name: table1-100k
datasets:
- spec: datasets/Hopper-v5-medium-expert.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-replay.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-replay.hdf5
  env: null
algos:
- label: bc-cos
  algo: bc
  options:
    policy_lr_schedule: cosine
- label: td3bc
  algo: td3bc
  options: {}
- label: iql-cos
  algo: iql
  options:
    policy_lr_schedule: cosine
- label: vaco-cos
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    policy_lr_schedule: cosine
    meta_prior: none
    meta_use_advantage: false
- label: vaco-val
  algo: vaco
  options:
    outer_states: data
    action_term: 1.0
    action_advantage: value
    meta_use_advantage: true
    policy_lr_schedule: cosine
    meta_prior: none
- label: vaco-wval
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    action_advantage: value
    meta_use_advantage: true
    policy_lr_schedule: cosine
    meta_prior: none
- label: vaco-wval-r100
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    action_advantage: value
    meta_use_advantage: true
    weight_ratio: 100.0
    policy_lr_schedule: cosine
    meta_prior: none
- label: awr-cos
  algo: bc-awr
  options:
    policy_lr_schedule: cosine
- label: awr-r20-cos
  algo: bc-awr
  options:
    policy_lr_schedule: cosine
    weight_ratio: 20.0
- label: vaco-awr
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.0
    meta_use_advantage: true
    meta_prior: awr
    meta_prior_max: 100.0
    weight_ratio: 20.0
    policy_lr_schedule: cosine
- label: vaco-awr5
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.0
    meta_use_advantage: true
    meta_prior: awr
    meta_prior_max: 5.0
    weight_ratio: 20.0
    policy_lr_schedule: cosine
seeds:
- 0
- 1
- 2
- 3
- 4
run:
  steps: 100000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
options:
  normalize_states: true
overrides: {}
out: benchmarks/results/table1-100k

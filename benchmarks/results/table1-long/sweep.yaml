name: table1-long
datasets:
- spec: datasets/Hopper-v5-medium-expert.hdf5
  env: null
algos:
- label: bc
  algo: bc
  options:
    normalize_states: false
- label: iql
  algo: iql
  options:
    normalize_states: false
- label: vaco-wstates
  algo: vaco
  options:
    outer_states: weighted
    normalize_states: false
    action_term: 0.0
    policy_lr_schedule: constant
    meta_prior: none
    meta_use_advantage: false
- label: bc-n
  algo: bc
  options:
    normalize_states: true
    policy_lr_schedule: constant
- label: iql-n
  algo: iql
  options:
    normalize_states: true
    policy_lr_schedule: constant
- label: vaco-cos
  algo: vaco
  options:
    normalize_states: true
    outer_states: weighted
    action_term: 1.0
    policy_lr_schedule: cosine
    meta_prior: none
    meta_use_advantage: false
- label: td3bc
  algo: td3bc
  options: {}
- label: vaco-awr5
  algo: vaco
  options:
    normalize_states: true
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
run:
  steps: 200000
  chunk: 1000
  eval_every: 20000
  eval_episodes: 10
  final_eval_episodes: 50
options: {}
overrides: {}
out: benchmarks/results/table1-long

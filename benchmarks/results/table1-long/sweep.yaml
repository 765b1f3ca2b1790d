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
- label: td3bc
  algo: td3bc
  options: {}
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

name: table1-rebuilt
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
- label: bc
  algo: bc
  options:
    normalize_states: false
- label: td3bc
  algo: td3bc
  options: {}
- label: iql
  algo: iql
  options:
    normalize_states: false
- label: vaco
  algo: vaco
  options:
    outer_states: data
    normalize_states: false
    action_term: 0.0
    policy_lr_schedule: constant
- label: vaco-wstates
  algo: vaco
  options:
    outer_states: weighted
    normalize_states: false
    action_term: 0.0
    policy_lr_schedule: constant
seeds:
- 0
- 1
- 2
- 3
- 4
run:
  steps: 50000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
options: {}
overrides: {}
out: benchmarks/results/table1-rebuilt

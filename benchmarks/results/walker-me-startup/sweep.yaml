name: walker-me-startup
datasets:
- spec: datasets/Walker2d-v5-medium-expert-start_expert.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert-start_vaco.hdf5
  env: null
algos:
- label: bc-cos
  algo: bc
  options:
    policy_lr_schedule: cosine
seeds:
- 0
- 1
run:
  steps: 100000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
options:
  normalize_states: true
overrides: {}
out: benchmarks/results/walker-me-startup

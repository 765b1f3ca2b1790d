name: walker-me-reweighted
datasets:
- spec: datasets/Walker2d-v5-medium-expert-vacow-weights.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert-vacow-tiers.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert-vacow-awr.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert-vacow-tiers-awr.hdf5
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
out: benchmarks/results/walker-me-reweighted

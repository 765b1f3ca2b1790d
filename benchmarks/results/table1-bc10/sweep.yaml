name: table1-bc10
datasets:
- spec: datasets/Walker2d-v5-medium-replay-best10.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-replay-best10.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-expert-best10.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert-best10.hdf5
  env: null
algos:
- label: bc10-cos
  algo: bc
  options:
    policy_lr_schedule: cosine
seeds:
- 0
- 1
- 2
run:
  steps: 50000
  chunk: 1000
  eval_every: 10000
  eval_episodes: 10
  final_eval_episodes: 50
options:
  normalize_states: true
overrides: {}
out: benchmarks/results/table1-bc10

name: hopper-me-batch
datasets:
- spec: datasets/Hopper-v5-medium-expert-best27.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-expert.hdf5
  env: null
algos:
- label: bc-cos-b82
  algo: bc
  options:
    policy_lr_schedule: cosine
    batch_size: 82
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
out: benchmarks/results/hopper-me-batch

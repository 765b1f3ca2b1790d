name: table1-weights
datasets:
- spec: datasets/Walker2d-v5-medium-replay.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-replay.hdf5
  env: null
- spec: datasets/Hopper-v5-medium-expert.hdf5
  env: null
- spec: datasets/Walker2d-v5-medium-expert.hdf5
  env: null
algos:
- label: sa-g2-b1-r20
  algo: bc-state-adv
  options:
    state_scale: 2.0
    advantage_scale: 1.0
    weight_ratio: 20.0
- label: sa-g4-b4-r1000
  algo: bc-state-adv
  options:
    state_scale: 4.0
    advantage_scale: 4.0
    weight_ratio: 1000.0
- label: sa-g4-b2-r1000
  algo: bc-state-adv
  options:
    state_scale: 4.0
    advantage_scale: 2.0
    weight_ratio: 1000.0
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
  policy_lr_schedule: cosine
overrides: {}
out: benchmarks/results/table1-weights

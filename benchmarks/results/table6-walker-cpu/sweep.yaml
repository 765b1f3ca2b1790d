name: table6-walker-cpu
datasets:
- spec: datasets/vd4rl/walker_walk/medium_expert/84px
  env: null
algos:
- label: bc
  algo: bc
  options: {}
- label: td3bc
  algo: td3bc
  options: {}
- label: vaco
  algo: vaco
  options: {}
seeds:
- 0
- 1
- 2
run:
  steps: 300
  chunk: 25
  eval_every: 0
  eval_episodes: 5
options:
  batch_size: 32
overrides: {}
out: benchmarks/results/table6-walker-cpu

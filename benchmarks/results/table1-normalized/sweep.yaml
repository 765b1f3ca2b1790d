name: table1-normalized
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
  options: {}
- label: iql
  algo: iql
  options: {}
- label: vaco-wstates
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.0
    policy_lr_schedule: constant
- label: vaco-action
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    policy_lr_schedule: constant
- label: vaco-r100
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    weight_ratio: 100.0
    policy_lr_schedule: constant
- label: vaco-cos
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    policy_lr_schedule: cosine
- label: vaco-a3
  algo: vaco
  options:
    outer_states: weighted
    action_term: 3.0
    policy_lr_schedule: cosine
- label: vaco-r5
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    weight_ratio: 5.0
    policy_lr_schedule: cosine
- label: vaco-adv
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    policy_lr_schedule: cosine
    meta_use_advantage: true
- label: iql-cos
  algo: iql
  options:
    policy_lr_schedule: cosine
- label: bc-cos
  algo: bc
  options:
    policy_lr_schedule: cosine
- label: vaco-exact
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    action_advantage: exact
    policy_lr_schedule: cosine
- label: vaco-ent
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    meta_entropy: 1.0
    policy_lr_schedule: cosine
- label: vaco-xdata
  algo: vaco
  options:
    outer_states: data
    action_term: 1.0
    action_advantage: exact
    policy_lr_schedule: cosine
- label: awr-cos
  algo: bc-awr
  options:
    policy_lr_schedule: cosine
- label: awr-r20-cos
  algo: bc-awr
  options:
    policy_lr_schedule: cosine
    weight_ratio: 20.0
- label: vaco-val
  algo: vaco
  options:
    outer_states: data
    action_term: 1.0
    action_advantage: value
    meta_use_advantage: true
    policy_lr_schedule: cosine
- label: vaco-wval
  algo: vaco
  options:
    outer_states: weighted
    action_term: 1.0
    action_advantage: value
    meta_use_advantage: true
    policy_lr_schedule: cosine
- label: vaco-soft
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.5
    policy_lr_schedule: cosine
- label: vaco-sharp
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 1000.0
    policy_lr_schedule: cosine
- label: vaco-sharp-r100
  algo: vaco
  options:
    outer_states: weighted
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 100.0
    policy_lr_schedule: cosine
- label: vaco-vsharp
  algo: vaco
  options:
    outer_states: weighted
    state_term: critic
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 1000.0
    policy_lr_schedule: cosine
- label: vaco-csharp
  algo: vaco
  options:
    outer_states: weighted
    state_term: critic
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 1000.0
    meta_center_logits: true
    policy_lr_schedule: cosine
- label: vaco-msharp
  algo: vaco
  options:
    outer_states: weighted
    state_term: critic
    action_term: 0.5
    action_advantage: value
    meta_use_advantage: true
    meta_entropy: 0.25
    weight_ratio: 1000.0
    meta_center_logits: true
    meta_center_by: median
    policy_lr_schedule: cosine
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
options:
  normalize_states: true
overrides: {}
out: benchmarks/results/table1-normalized

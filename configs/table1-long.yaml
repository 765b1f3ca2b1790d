# Issue 19 point 4's longer check: does the order on hopper-medium-expert hold as the budget
# grows? BC, IQL and VACO at 200k updates per phase (VACO: 200k value steps, then 200k
# bi-level steps; BC and IQL: 200k updates), 2 seeds, on the same rebuilt tier
# and with the same evaluation as configs/table1-rebuilt.yaml (10 episodes every 20k updates,
# 50 at the end). `python -m benchmarks.grid configs/table1-long.yaml --commit` skips committed
# cells, so a grid cut short continues from a fresh clone. VACO runs as the grid chose it,
# vaco-wstates (outer_states=weighted; configs/table1-rebuilt.yaml, vaco-design.md).
# These cells ran on raw states, vaco's locomotion default when they ran: the columns pin
# normalize_states: false (and VACO's outer_states) so that a rerun repeats them; TD3+BC
# standardises states as it always did. configs/table1-normalized.yaml is the same protocol
# with states standardised, the locomotion default since.
# bc-n, iql-n and vaco-cos are the same check with today's locomotion defaults, pinned so that a
# rerun repeats them: states standardised for all three, and VACO as vaco-cos (outer_states
# weighted, action_term 1, a cosine policy learning rate; configs/table1-normalized.yaml), the
# locomotion default since 41b3a62. BC and IQL keep their own default constant rate.
# vaco-awr5 is VACO's locomotion default since configs/table1-100k.yaml's column of that name
# (IQL's weights clipped at 5 times a learned bounded correction), pinned in full.
# td3bc is TD3+BC at the same budget (200k updates, states standardised as it always does):
# at 50k it trails BC on this tier (configs/table1-rebuilt.yaml, five seeds), where on D4RL
# at 1M it is far above; the column asks whether that too is the budget.
name: table1-long
datasets:
  - datasets/Hopper-v5-medium-expert.hdf5
algos:
  - {label: bc, algo: bc, options: {normalize_states: false}}
  - {label: iql, algo: iql, options: {normalize_states: false}}
  - {label: vaco-wstates, algo: vaco, options: {outer_states: weighted, normalize_states: false, action_term: 0.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
  - {label: bc-n, algo: bc, options: {normalize_states: true, policy_lr_schedule: constant}}
  - {label: iql-n, algo: iql, options: {normalize_states: true, policy_lr_schedule: constant}}
  - label: vaco-cos
    algo: vaco
    options:
      normalize_states: true
      outer_states: weighted
      action_term: 1.0
      policy_lr_schedule: cosine
      meta_prior: none
      meta_use_advantage: false
  - {label: td3bc, algo: td3bc}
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
seeds: [0, 1]
run: {steps: 200000, chunk: 1000, eval_every: 20000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-long

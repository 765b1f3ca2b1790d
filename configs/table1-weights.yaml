# Issue 19: do weights that meet point 3 score, when applied as they are? The weight family
# that benchmarks/weight_families.py scores, w proportional to exp(g z(V(s)) + b z(Q - V))
# within a ratio r, on a frozen IQL critic (bc-state-adv, vaco/algos/weighted.py), so a
# member's score is known apart from how well VACO's meta network learns it. The members
# are three that meet point 3 on the four seed-0 vaco-cos critics with V(s) as the state
# input (expert half 65-98% of the weight, Pearson(episode mean weight, return) +0.54 to
# +0.97): g 2 b 1 r 20, vaco-soft's target; g 4 b 4 r 1000, the one that orders actions
# inside episodes most (Pearson with Q - V +0.41 on walker2d-medium-replay); g 4 b 2 r 1000,
# the most concentrated (53% of the weight on a tenth of the rows there). Against them in
# configs/table1-normalized.yaml: awr-r20-cos (IQL's weights at VACO's bound), iql-cos,
# vaco-cos and bc-cos, at the same protocol (states standardised, a cosine policy rate,
# 50k + 50k updates, 10 episodes every 10k, 50 at the end).
# `python -m benchmarks.grid configs/table1-weights.yaml --commit` continues it.
name: table1-weights
datasets:
  - datasets/Walker2d-v5-medium-replay.hdf5
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Hopper-v5-medium-expert.hdf5
  - datasets/Walker2d-v5-medium-expert.hdf5
options: {normalize_states: true, policy_lr_schedule: cosine}
algos:
  - label: sa-g2-b1-r20
    algo: bc-state-adv
    options: {state_scale: 2.0, advantage_scale: 1.0, weight_ratio: 20.0}
  - label: sa-g4-b4-r1000
    algo: bc-state-adv
    options: {state_scale: 4.0, advantage_scale: 4.0, weight_ratio: 1000.0}
  - label: sa-g4-b2-r1000
    algo: bc-state-adv
    options: {state_scale: 4.0, advantage_scale: 2.0, weight_ratio: 1000.0}
seeds: [0, 1, 2]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-weights

# Issue 19: what does ranking episodes by their return give? 10% BC (as CORL's
# any_percent_bc at discount 1 selects its data, a tenth of the episodes): BC on each rebuilt
# tier's best tenth of episodes by return (`vaco data filter TIER.hdf5 TIER-best10.hdf5`,
# which the grid runs for a missing -best10 file). It sees the episode's return, which
# VACO's meta network may not (point 3), so it is not a VACO configuration: it shows what an
# exact ranking of episodes by return (point 3's Pearson at 1) gives at one cut. Same protocol as configs/table1-normalized.yaml
# (states standardised, a cosine policy rate, 50k updates, 10 episodes every 10k, 50 at the
# end); against bc-cos, iql-cos and vaco-cos there.
# `python -m benchmarks.grid configs/table1-bc10.yaml --commit` continues it.
name: table1-bc10
datasets:
  - datasets/Walker2d-v5-medium-replay-best10.hdf5
  - datasets/Hopper-v5-medium-replay-best10.hdf5
  - datasets/Hopper-v5-medium-expert-best10.hdf5
  - datasets/Walker2d-v5-medium-expert-best10.hdf5
options: {normalize_states: true}
algos:
  - {label: bc10-cos, algo: bc, options: {policy_lr_schedule: cosine}}
seeds: [0, 1, 2]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-bc10

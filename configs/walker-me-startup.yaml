# Issue 19 point 4's walker2d-medium-expert gap: vaco-cos's policies fall early in a few final
# episodes where IQL's do not, and its weights hold the first 100 steps of every episode at the
# bound's floor, so an episode's start is mostly medium behaviour in what the policy clones.
# Plain BC at table1-100k's protocol on the tier's expert half with the start-up rows re-mixed
# (benchmarks/startup_mix.py; --keep-start 0.15 and --medium-start 1.9 are the shares vaco-cos
# seed 3's final weights give, see vaco-design.md):
#   python -m benchmarks.startup_mix datasets/Walker2d-v5-medium-expert.hdf5 datasets/Walker2d-v5-medium-expert-start_expert.hdf5
#   ... start_vaco.hdf5 --keep-start 0.15 --medium-start 1.9
# expert: the expert half as it is; vaco: its start-up rows kept at 0.15 of their share, and
# 1.9 medium start-up rows added for each expert one, VACO's profile. (--keep-start alone or
# --medium-start alone would split the two; with the profile harmless, they were not run.)
name: walker-me-startup
datasets:
  - datasets/Walker2d-v5-medium-expert-start_expert.hdf5
  - datasets/Walker2d-v5-medium-expert-start_vaco.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
seeds: [0, 1]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/walker-me-startup

# Issue 19 point 4's open gap: on hopper-medium-expert at 100k updates VACO's weights put 77-80%
# of the weight on the expert half, yet its policy scores below BC's on all the data. This asks
# whether BC on the better data alone does better or worse than BC on all of it, at
# table1-100k's protocol. The filtered files come from `vaco data filter`:
#   vaco data filter datasets/Hopper-v5-medium-expert.hdf5 datasets/Hopper-v5-medium-expert-best27.hdf5 --best 0.2688
#   vaco data filter datasets/Hopper-v5-medium-expert.hdf5 datasets/Hopper-v5-medium-expert-best10.hdf5 --best 0.1
# best27 keeps the 1039 episodes of highest return: the expert half's 1040 episodes but one
# (0.2688 is the expert half's share of the episodes); best10 keeps the top 386 episodes.
name: hopper-me-filtered
datasets:
  - datasets/Hopper-v5-medium-expert-best27.hdf5
  - datasets/Hopper-v5-medium-expert-best10.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
seeds: [0, 1, 2]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/hopper-me-filtered

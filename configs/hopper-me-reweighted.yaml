# Issue 19 point 4's open gap, third question (after configs/hopper-me-filtered.yaml and
# configs/hopper-me-batch.yaml): plain BC on hopper-medium-expert resampled by the final meta
# weights of table1-100k's vaco-cos seed 1 (the seed whose policy swung), as
# benchmarks/resample_by_weights.py draws it from `vaco data score`'s weights.npz:
#   vacow-weights: each row drawn by its own weight;
#   vacow-tiers: the same tier shares (expert 0.782, medium 0.218), even inside each tier.
# If BC swings on the first and holds on the second, VACO's gap there lies in how the weights
# are spread inside the tiers, not in how much weight the expert half gets.
name: hopper-me-reweighted
datasets:
  - datasets/Hopper-v5-medium-expert-vacow-weights.hdf5
  - datasets/Hopper-v5-medium-expert-vacow-tiers.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
seeds: [0, 1, 2]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/hopper-me-reweighted

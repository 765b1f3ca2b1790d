# Issue 19 point 4's walker2d-medium-expert gap, after configs/walker-me-startup.yaml (whose
# start-up profile alone did not make BC fall): plain BC on walker2d-medium-expert resampled by
# the final meta weights of table1-100k's vaco-cos seed 4, as configs/hopper-me-reweighted.yaml
# asks it on hopper:
#   vaco data score benchmarks/results/table1-100k/Walker2d-v5-medium-expert/vaco-cos/seed4 --out SCORES
#   python -m benchmarks.resample_by_weights datasets/Walker2d-v5-medium-expert.hdf5 SCORES/weights.npz datasets/Walker2d-v5-medium-expert-vacow-weights.hdf5 --mode weights
#   python -m benchmarks.resample_by_weights ... datasets/Walker2d-v5-medium-expert-vacow-tiers.hdf5 --mode tiers
#   ... --mode awr and --mode tiers-awr, to ...-vacow-awr.hdf5 and ...-vacow-tiers-awr.hdf5
# vacow-weights: each row drawn by its own weight; vacow-tiers: the same tier shares, even
# inside each tier; vacow-awr: IQL's weights exp(3 A) from the same critic, every row;
# vacow-tiers-awr: the tier shares of vacow-tiers, spread inside each tier by IQL's weights.
# The checkpoint the weights come from is not committed, so a fresh clone re-runs that cell
# first.
name: walker-me-reweighted
datasets:
  - datasets/Walker2d-v5-medium-expert-vacow-weights.hdf5
  - datasets/Walker2d-v5-medium-expert-vacow-tiers.hdf5
  - datasets/Walker2d-v5-medium-expert-vacow-awr.hdf5
  - datasets/Walker2d-v5-medium-expert-vacow-tiers-awr.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
seeds: [0, 1]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/walker-me-reweighted

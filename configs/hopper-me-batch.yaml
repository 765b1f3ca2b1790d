# Issue 19 point 4's open gap, second question (the first: configs/hopper-me-filtered.yaml).
# VACO's weighted batches of 256 on hopper-medium-expert have an effective sample share of
# 0.32-0.35 at 100k updates, so its policy gradient is about as noisy as an unweighted batch
# of 82. Does BC at a batch of 82 swing between evaluations as VACO's policy does, on the
# expert half alone (best27, where BC at 256 holds at 103-104) and on all the data?
name: hopper-me-batch
datasets:
  - datasets/Hopper-v5-medium-expert-best27.hdf5
  - datasets/Hopper-v5-medium-expert.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos-b82, algo: bc, options: {policy_lr_schedule: cosine, batch_size: 82}}
seeds: [0, 1]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/hopper-me-batch

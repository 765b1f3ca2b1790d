# Issue 19 point 4's open gap, a first candidate fix (vaco-design.md, "Where VACO's
# hopper-medium-expert gap lies"): VACO's locomotion default with the action term at three
# times the state term's spread (action_term 3, against 1), so that the weights lean on the
# first-order advantage of a row's action, which can tell expert from medium actions where the
# tiers share their states (every episode's start), and less on the state's value, which
# puts every episode's first 100 steps at the bound's floor. Seed 1 first: the seed whose
# vaco-cos policy swung at 100k.
name: hopper-me-action3
datasets:
  - datasets/Hopper-v5-medium-expert.hdf5
options: {normalize_states: true}
algos:
  - label: vaco-a3
    algo: vaco
    options:
      outer_states: weighted
      action_term: 3.0
      policy_lr_schedule: cosine
seeds: [1, 0]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/hopper-me-action3

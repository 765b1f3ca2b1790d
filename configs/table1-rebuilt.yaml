# Issue 19's protocol: Table 1's medium-expert and medium-replay rows on the zoo's Hopper and
# Walker2d tiers rebuilt at D4RL's sizes (1M medium + 1M expert transitions; medium-replay is
# SAC's buffer up to the medium snapshot), 50k updates per phase (VACO: 50k value steps, then
# 50k bi-level steps), 10 evaluation episodes every 10k updates and 50 at the end, 5 seeds
# (seeds 0-2 ran first for every cell; 3 seeds did not decide VACO against BC on Hopper, so
# `--cells 'Hopper-*/bc/seed[34],Hopper-*/vaco-wstates/seed[34]'` runs those first).
# Tables report the final score and each seed's mean of its last three evaluations.
# `python -m benchmarks.grid configs/table1-rebuilt.yaml --commit` records the missing
# datasets (as `vaco data record hopper-medium-expert-v5 --no-minari` does), skips the cells
# already committed under `out`, and commits each new cell as it finishes;
# `vaco report benchmarks/results/table1-rebuilt` renders what has finished.
# vaco-wstates is VACO with outer_states=weighted: the outer objective averages Q over the
# weighted batch, so the weights can value states (benchmarks/results/vaco-design.md);
# `python -m benchmarks.grid configs/table1-rebuilt.yaml --labels vaco-wstates --commit`.
# These cells ran on raw states, vaco's locomotion default when they ran: the columns pin
# normalize_states: false (and VACO's outer_states) so that a rerun repeats them; TD3+BC
# standardises states as it always did. configs/table1-normalized.yaml is the same protocol
# with states standardised, the locomotion default since.
name: table1-rebuilt
datasets:
  - datasets/Hopper-v5-medium-expert.hdf5
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Walker2d-v5-medium-expert.hdf5
  - datasets/Walker2d-v5-medium-replay.hdf5
# The vaco column is the paper's path (outer_states=data), vaco's default when the grid began.
algos:
  - {label: bc, algo: bc, options: {normalize_states: false}}
  - td3bc
  - {label: iql, algo: iql, options: {normalize_states: false}}
  - {label: vaco, algo: vaco, options: {outer_states: data, normalize_states: false, action_term: 0.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
  - {label: vaco-wstates, algo: vaco, options: {outer_states: weighted, normalize_states: false, action_term: 0.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
seeds: [0, 1, 2, 3, 4]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-rebuilt

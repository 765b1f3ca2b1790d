# Issue 19: is the zoo's recording the reason IQL trails BC? The same protocol as
# table1-rebuilt on a second Hopper medium-expert recording made by a new SAC run (seed 1,
# 300k steps, the same trainer), its tiers at D4RL's sizes. Record it first (about an hour
# of SAC on a 2-core CPU):
#   vaco data record Hopper-v5 --tiers medium,expert,medium-expert,medium-replay \
#       --size 1000000 --sac-steps 300000 --seed 1 --no-minari --out datasets/hopper-sac1
# then `vaco sweep configs/table1-second-recording.yaml`.
# These cells ran on raw states, vaco's locomotion default when they ran: the columns pin
# normalize_states: false (and VACO's outer_states) so that a rerun repeats them; TD3+BC
# standardises states as it always did. configs/table1-normalized.yaml is the same protocol
# with states standardised, the locomotion default since.
name: table1-second-recording
datasets:
  - datasets/hopper-sac1/Hopper-v5-medium-expert.hdf5
algos:
  - {label: bc, algo: bc, options: {normalize_states: false}}
  - {label: iql, algo: iql, options: {normalize_states: false}}
seeds: [0]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-second-recording

# Table 1's classic rows and VACO on two of the zoo's v5 tiers, sized for a 2-core CPU
# (37 minutes here, with other work on the machine): 20k updates per phase, 3 seeds, 10 evaluation episodes every 5k updates.
# Record the data first:
#   vaco data record hopper-medium-replay-v5 --no-minari
#   vaco data record hopper-medium-expert-v5 --size 100000 --no-minari
# These cells ran on raw states, vaco's locomotion default when they ran: the columns pin
# normalize_states: false (and VACO's outer_states) so that a rerun repeats them; TD3+BC
# standardises states as it always did. configs/table1-normalized.yaml is the same protocol
# with states standardised, the locomotion default since.
name: table1-v5-cpu
datasets:
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Hopper-v5-medium-expert.hdf5
# CQL is left out here: its conservative penalty evaluates both critics at 30 sampled actions
# per state, 14.9 GFLOP per update by XLA's cost analysis against IQL's 0.53, and one
# single-threaded process on this CPU made 5.8 CQL updates/s against IQL's 180, so 20k
# updates would take about an hour per cell. configs/table1-v5.yaml has it, for a GPU or a
# cluster.
algos:
  - {label: bc, algo: bc, options: {normalize_states: false}}
  - td3bc
  - {label: iql, algo: iql, options: {normalize_states: false}}
  - {label: vaco, algo: vaco, options: {outer_states: data, normalize_states: false, action_term: 0.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
seeds: [0, 1, 2]
run: {steps: 20000, chunk: 1000, eval_every: 5000, eval_episodes: 10}

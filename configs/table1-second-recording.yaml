# Issue 19: is the zoo's recording the reason IQL trails BC? The same protocol as
# table1-rebuilt on a second Hopper medium-expert recording made by a new SAC run (seed 1,
# 300k steps, the same trainer), its tiers at D4RL's sizes. Record it first (about an hour
# of SAC on a 2-core CPU):
#   vaco data record Hopper-v5 --tiers medium,expert,medium-expert,medium-replay \
#       --size 1000000 --sac-steps 300000 --seed 1 --no-minari --out datasets/hopper-sac1
# then `vaco sweep configs/table1-second-recording.yaml`.
name: table1-second-recording
datasets:
  - datasets/hopper-sac1/Hopper-v5-medium-expert.hdf5
algos: [bc, iql]
seeds: [0]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-second-recording

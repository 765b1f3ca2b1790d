# Table 1's classic rows and VACO on two of the zoo's v5 tiers, sized for a 2-core CPU
# (about an hour): 20k updates per phase, 3 seeds, 10 evaluation episodes every 5k updates.
# Record the data first:
#   vaco data record hopper-medium-replay-v5 --no-minari
#   vaco data record hopper-medium-expert-v5 --size 100000 --no-minari
name: table1-v5-cpu
datasets:
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Hopper-v5-medium-expert.hdf5
algos: [bc, td3bc, iql, cql, vaco]
seeds: [0, 1, 2]
run: {steps: 20000, chunk: 1000, eval_every: 5000, eval_episodes: 10}

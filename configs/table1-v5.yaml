# Table 1's locomotion grid on the zoo's v5 tiers at the paper's budget: 1M updates per
# phase (VACO: 1M value steps, then 1M bi-level steps), 10 evaluation episodes every 50k
# updates, 5 seeds. Hours per cell on a CPU: run it on a GPU or a Ray cluster.
# Record the 12 datasets first, e.g. `vaco data record hopper-medium-v5 --no-minari`.
name: table1-v5
datasets:
  - datasets/Hopper-v5-medium.hdf5
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Hopper-v5-medium-expert.hdf5
  - datasets/Hopper-v5-expert.hdf5
  - datasets/HalfCheetah-v5-medium.hdf5
  - datasets/HalfCheetah-v5-medium-replay.hdf5
  - datasets/HalfCheetah-v5-medium-expert.hdf5
  - datasets/HalfCheetah-v5-expert.hdf5
  - datasets/Walker2d-v5-medium.hdf5
  - datasets/Walker2d-v5-medium-replay.hdf5
  - datasets/Walker2d-v5-medium-expert.hdf5
  - datasets/Walker2d-v5-expert.hdf5
# vaco: its locomotion default (vaco-awr5: IQL's weights clipped at 5 times a learned
# correction, over the weighted states); vaco-paper: Eq. 6 as the paper wrote it
algos: [bc, td3bc, iql, cql, vaco, vaco-paper]
seeds: [0, 1, 2, 3, 4]
run: {steps: 1000000, chunk: 5000, eval_every: 50000, eval_episodes: 10}

# Table 1 on D4RL's own locomotion v2 files, as the paper ran it: 1M updates per phase,
# 10 evaluation episodes, 5 seeds. D4RL's files name no environment, so each entry names the
# Gymnasium one it is evaluated in (D4RL used the v2 MuJoCo environments; Gymnasium's v5
# have the same observation and action spaces). Download the files with D4RL (they live in
# ~/.d4rl/datasets) and point `spec` at them.
name: table1-d4rl-v2
datasets:
  - {spec: d4rl/hopper_medium-v2.hdf5, env: Hopper-v5}
  - {spec: d4rl/hopper_medium_replay-v2.hdf5, env: Hopper-v5}
  - {spec: d4rl/hopper_medium_expert-v2.hdf5, env: Hopper-v5}
  - {spec: d4rl/hopper_expert-v2.hdf5, env: Hopper-v5}
  - {spec: d4rl/halfcheetah_medium-v2.hdf5, env: HalfCheetah-v5}
  - {spec: d4rl/halfcheetah_medium_replay-v2.hdf5, env: HalfCheetah-v5}
  - {spec: d4rl/halfcheetah_medium_expert-v2.hdf5, env: HalfCheetah-v5}
  - {spec: d4rl/halfcheetah_expert-v2.hdf5, env: HalfCheetah-v5}
  - {spec: d4rl/walker2d_medium-v2.hdf5, env: Walker2d-v5}
  - {spec: d4rl/walker2d_medium_replay-v2.hdf5, env: Walker2d-v5}
  - {spec: d4rl/walker2d_medium_expert-v2.hdf5, env: Walker2d-v5}
  - {spec: d4rl/walker2d_expert-v2.hdf5, env: Walker2d-v5}
# vaco: its locomotion default (vaco-awr5: IQL's weights clipped at 5 times a learned
# correction, over the weighted states); vaco-paper: Eq. 6 as the paper wrote it
algos: [bc, td3bc, iql, cql, vaco, vaco-paper]
seeds: [0, 1, 2, 3, 4]
run: {steps: 1000000, chunk: 5000, eval_every: 50000, eval_episodes: 10}

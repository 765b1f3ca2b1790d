# The paper's Table 6: V-D4RL from pixels (walker-walk, cheetah-run, humanoid-walk; medium and
# expert), BC, DrQ+BC (vaco's TD3+BC behind DrQ's encoder), IQL and VACO, 3 seeds, 10
# evaluation episodes, scores as return / 10. V-D4RL's files are not bundled: download them
# (see V-D4RL's README) so that vd4rl_data/main/TASK/TIER/84px holds the hdf5 shards, then
#   vaco sweep configs/table6-vd4rl.yaml
#   vaco report runs/table6-vd4rl
# The budget is this config's, not the paper's (which it does not state); evaluation renders
# each task at 84px with V-D4RL's action repeat 2 and 3-frame stack (the `vaco[pixels]` extra).
name: table6-vd4rl
datasets:
  - vd4rl_data/main/walker_walk/medium/84px
  - vd4rl_data/main/walker_walk/expert/84px
  - vd4rl_data/main/cheetah_run/medium/84px
  - vd4rl_data/main/cheetah_run/expert/84px
  - vd4rl_data/main/humanoid_walk/medium/84px
  - vd4rl_data/main/humanoid_walk/expert/84px
algos: [bc, td3bc, iql, vaco]
seeds: [0, 1, 2]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10}
out: runs/table6-vd4rl

# Issue 20's small CPU grid: Table 6's methods on vaco's own walker-walk pixel tier, at the
# budget a 2-core CPU allows in part of a session. The data: `vaco data record walker_walk
# --pixels 84 --tiers random,medium,expert,medium-expert --size 10000 --sac-steps 100000
# --reference-episodes 20 --out datasets/vd4rl` (a SAC on walker-walk's states, its medium
# and final snapshots acting with sampled actions, frames rendered at 84px; 10k transitions
# per tier, so medium-expert is 20k). BC, DrQ+BC (TD3+BC behind DrQ's encoder) and VACO,
# 3 seeds, 2000 updates per phase at batch 64 (VACO: 2000 value steps, then 2000 bi-level
# steps), one evaluation of 5 episodes at the end; V-D4RL's score is return / 10.
#   python -m benchmarks.grid configs/table6-walker-cpu.yaml --commit
#   vaco report benchmarks/results/table6-walker-cpu
name: table6-walker-cpu
datasets:
  - datasets/vd4rl/walker_walk/medium_expert/84px
algos: [bc, td3bc, vaco]
seeds: [0, 1, 2]
run: {steps: 2000, chunk: 500, eval_every: 0, eval_episodes: 5}
options: {batch_size: 64}
out: benchmarks/results/table6-walker-cpu

# Issue 20's small CPU grid: Table 6's methods on vaco's own walker-walk pixel tier, at the
# budget a 2-core CPU allows in part of a session. The data: `vaco data record walker_walk
# --pixels 84 --tiers random,medium,expert,medium-expert --size 10000 --sac-steps 100000
# --reference-episodes 20 --out datasets/vd4rl` (a SAC on walker-walk's states, its medium
# and final snapshots acting with sampled actions, frames rendered at 84px; 10k transitions
# per tier, so medium-expert is 20k). BC, DrQ+BC (TD3+BC behind DrQ's encoder) and VACO,
# 3 seeds, 300 updates per phase at batch 32 (VACO: 300 value steps, then 300 bi-level
# steps), one evaluation of 5 episodes at the end; V-D4RL's score is return / 10. The budget
# is small because a pixel update is slow on this CPU: DrQ's encoder gradient took 0.7-1.0 s
# for a batch of 32, and XLA ran it 7 times slower inside a loop, so on a CPU a pixel run's
# chunks are unrolled (`Run.unroll_chunks`) and kept short (25 updates, each compiled).
# BC made 0.7 s per update at batch 32 on one busy core. The grid takes more than a
# session; it is committed cell by cell and continues where it stopped.
#   python -m benchmarks.grid configs/table6-walker-cpu.yaml --commit
#   vaco report benchmarks/results/table6-walker-cpu
name: table6-walker-cpu
datasets:
  - datasets/vd4rl/walker_walk/medium_expert/84px
algos: [bc, td3bc, vaco]
seeds: [0, 1, 2]
run: {steps: 300, chunk: 25, eval_every: 0, eval_episodes: 5}
options: {batch_size: 32}
out: benchmarks/results/table6-walker-cpu

# Table 2's AntMaze grid on Minari's D4RL ports at the paper's budget: 1M updates per phase
# (VACO: 1M value steps, then 1M bi-level steps), 5 seeds. Evaluation follows the AntMaze
# domain's conventions (vaco/data/domains.py): 100 episodes that end at the goal, so the
# normalised score is the success rate in percent; expectile 0.9 and beta 10; reward - 1.
# Needs the internet once (Minari downloads the datasets) and `pip install 'vaco[robotics,minari]'`.
name: table2-antmaze
datasets:
  - D4RL/antmaze/umaze-v1
  - D4RL/antmaze/umaze-diverse-v1
  - D4RL/antmaze/medium-play-v1
  - D4RL/antmaze/medium-diverse-v1
  - D4RL/antmaze/large-play-v1
  - D4RL/antmaze/large-diverse-v1
algos: [bc, td3bc, iql, cql, vaco]
seeds: [0, 1, 2, 3, 4]
run: {steps: 1000000, chunk: 5000, eval_every: 50000}

# Table 5's Kitchen grid on Minari's D4RL ports: 10 evaluation episodes of up to 280 steps
# over 3 seeds; each task counts once and the episode ends when all four are done, so the
# normalised score is 25 per task completed (vaco/data/domains.py). 1M updates per phase.
# Needs the internet once (Minari downloads the datasets) and `pip install 'vaco[robotics,minari]'`.
name: table5-kitchen
datasets:
  - D4RL/kitchen/complete-v2
  - D4RL/kitchen/partial-v2
  - D4RL/kitchen/mixed-v2
algos: [bc, td3bc, iql, cql, vaco]
seeds: [0, 1, 2]
run: {steps: 1000000, chunk: 5000, eval_every: 50000}

# Table 4's Adroit grid on Minari's D4RL ports: 10 evaluation episodes over 3 seeds (the
# paper's protocol), 1M updates per phase, IQL's Adroit beta 0.5 and policy dropout 0.1 (vaco/data/domains.py).
# Needs the internet once (Minari downloads the datasets) and `pip install 'vaco[robotics,minari]'`.
name: table4-adroit
datasets:
  - D4RL/pen/human-v2
  - D4RL/pen/cloned-v2
  - D4RL/pen/expert-v2
  - D4RL/door/human-v2
  - D4RL/door/cloned-v2
  - D4RL/door/expert-v2
  - D4RL/hammer/human-v2
  - D4RL/hammer/cloned-v2
  - D4RL/hammer/expert-v2
  - D4RL/relocate/human-v2
  - D4RL/relocate/cloned-v2
  - D4RL/relocate/expert-v2
algos: [bc, td3bc, iql, cql, vaco]
seeds: [0, 1, 2]
run: {steps: 1000000, chunk: 5000, eval_every: 50000}

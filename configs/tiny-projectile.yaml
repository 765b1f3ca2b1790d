# A sweep that finishes in about a minute on a 2-core CPU: the sweep machinery end to end.
name: tiny-projectile
datasets: [projectile, projectile-medium-expert]
algos: [bc, iql, vaco]
seeds: [0, 1]
run: {steps: 400, chunk: 200, eval_every: 200, eval_episodes: 20}
options: {hidden: 32, batch_size: 64}

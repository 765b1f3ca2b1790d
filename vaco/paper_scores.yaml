# Published normalised scores from the VACO paper (cited, never our results): Tables 1
# (D4RL locomotion v2, 10 evaluations x 5 seeds), 2 (AntMaze, 100 x 5), 4 (Adroit, 10 x 3)
# and 5 (Kitchen). One entry per table, row (the paper's method name) and task (D4RL's task
# name without its version); `std` where the paper prints one. Transcribed from
# the paper's text; `vaco report` shows them beside ours, in their own columns.
# Table 1 has no BC row. Table 6 (V-D4RL, from pixels, 10 evaluations x 3 seeds) scores
# return / 10; its task names are V-D4RL's (walker_walk/medium -> walker-walk-medium).
source: "VACO: Value-aligned Behavior Cloning via Bi-level Optimization"
scores:
- table: 1
  row: TD3+BC
  task: hopper-medium
  score: 59.3
- table: 1
  row: TD3+BC
  task: hopper-medium-replay
  score: 60.9
- table: 1
  row: TD3+BC
  task: hopper-medium-expert
  score: 98.0
- table: 1
  row: TD3+BC
  task: hopper-expert
  score: 109.6
- table: 1
  row: TD3+BC
  task: halfcheetah-medium
  score: 48.3
- table: 1
  row: TD3+BC
  task: halfcheetah-medium-replay
  score: 44.6
- table: 1
  row: TD3+BC
  task: halfcheetah-medium-expert
  score: 90.7
- table: 1
  row: TD3+BC
  task: halfcheetah-expert
  score: 93.4
- table: 1
  row: TD3+BC
  task: walker2d-medium
  score: 83.7
- table: 1
  row: TD3+BC
  task: walker2d-medium-replay
  score: 81.8
- table: 1
  row: TD3+BC
  task: walker2d-medium-expert
  score: 110.1
- table: 1
  row: TD3+BC
  task: walker2d-expert
  score: 110.0
- table: 1
  row: IQL
  task: hopper-medium
  score: 66.2
- table: 1
  row: IQL
  task: hopper-medium-replay
  score: 94.7
- table: 1
  row: IQL
  task: hopper-medium-expert
  score: 91.5
- table: 1
  row: IQL
  task: hopper-expert
  score: 108.8
- table: 1
  row: IQL
  task: halfcheetah-medium
  score: 47.4
- table: 1
  row: IQL
  task: halfcheetah-medium-replay
  score: 44.2
- table: 1
  row: IQL
  task: halfcheetah-medium-expert
  score: 86.7
- table: 1
  row: IQL
  task: halfcheetah-expert
  score: 95.0
- table: 1
  row: IQL
  task: walker2d-medium
  score: 78.3
- table: 1
  row: IQL
  task: walker2d-medium-replay
  score: 73.8
- table: 1
  row: IQL
  task: walker2d-medium-expert
  score: 109.6
- table: 1
  row: IQL
  task: walker2d-expert
  score: 109.4
- table: 1
  row: CQL
  task: hopper-medium
  score: 61.9
- table: 1
  row: CQL
  task: hopper-medium-replay
  score: 86.3
- table: 1
  row: CQL
  task: hopper-medium-expert
  score: 96.9
- table: 1
  row: CQL
  task: hopper-expert
  score: 106.5
- table: 1
  row: CQL
  task: halfcheetah-medium
  score: 46.9
- table: 1
  row: CQL
  task: halfcheetah-medium-replay
  score: 45.3
- table: 1
  row: CQL
  task: halfcheetah-medium-expert
  score: 95.0
- table: 1
  row: CQL
  task: halfcheetah-expert
  score: 97.3
- table: 1
  row: CQL
  task: walker2d-medium
  score: 79.5
- table: 1
  row: CQL
  task: walker2d-medium-replay
  score: 76.8
- table: 1
  row: CQL
  task: walker2d-medium-expert
  score: 109.1
- table: 1
  row: CQL
  task: walker2d-expert
  score: 109.3
- table: 1
  row: VACO
  task: hopper-medium
  score: 97.2
  std: 4.2
- table: 1
  row: VACO
  task: hopper-medium-replay
  score: 102.3
  std: 7.1
- table: 1
  row: VACO
  task: hopper-medium-expert
  score: 112.6
  std: 2.2
- table: 1
  row: VACO
  task: hopper-expert
  score: 114.0
  std: 4.5
- table: 1
  row: VACO
  task: halfcheetah-medium
  score: 60.2
  std: 2.4
- table: 1
  row: VACO
  task: halfcheetah-medium-replay
  score: 51.4
  std: 1.2
- table: 1
  row: VACO
  task: halfcheetah-medium-expert
  score: 98.3
  std: 7.2
- table: 1
  row: VACO
  task: halfcheetah-expert
  score: 100.6
  std: 1.5
- table: 1
  row: VACO
  task: walker2d-medium
  score: 88.8
  std: 1.8
- table: 1
  row: VACO
  task: walker2d-medium-replay
  score: 92.4
  std: 4.9
- table: 1
  row: VACO
  task: walker2d-medium-expert
  score: 114.5
  std: 0.3
- table: 1
  row: VACO
  task: walker2d-expert
  score: 112.9
  std: 0.6
- table: 2
  row: BC
  task: antmaze-umaze
  score: 65.0
- table: 2
  row: BC
  task: antmaze-umaze-diverse
  score: 55.0
- table: 2
  row: BC
  task: antmaze-medium-play
  score: 0.0
- table: 2
  row: BC
  task: antmaze-medium-diverse
  score: 0.0
- table: 2
  row: BC
  task: antmaze-large-play
  score: 0.0
- table: 2
  row: BC
  task: antmaze-large-diverse
  score: 0.0
- table: 2
  row: TD3+BC
  task: antmaze-umaze
  score: 66.3
- table: 2
  row: TD3+BC
  task: antmaze-umaze-diverse
  score: 53.8
- table: 2
  row: TD3+BC
  task: antmaze-medium-play
  score: 26.5
- table: 2
  row: TD3+BC
  task: antmaze-medium-diverse
  score: 25.9
- table: 2
  row: TD3+BC
  task: antmaze-large-play
  score: 0.0
- table: 2
  row: TD3+BC
  task: antmaze-large-diverse
  score: 0.0
- table: 2
  row: IQL
  task: antmaze-umaze
  score: 83.3
- table: 2
  row: IQL
  task: antmaze-umaze-diverse
  score: 70.6
- table: 2
  row: IQL
  task: antmaze-medium-play
  score: 64.6
- table: 2
  row: IQL
  task: antmaze-medium-diverse
  score: 61.7
- table: 2
  row: IQL
  task: antmaze-large-play
  score: 42.5
- table: 2
  row: IQL
  task: antmaze-large-diverse
  score: 27.6
- table: 2
  row: CQL
  task: antmaze-umaze
  score: 74.0
- table: 2
  row: CQL
  task: antmaze-umaze-diverse
  score: 84.0
- table: 2
  row: CQL
  task: antmaze-medium-play
  score: 61.2
- table: 2
  row: CQL
  task: antmaze-medium-diverse
  score: 53.7
- table: 2
  row: CQL
  task: antmaze-large-play
  score: 15.8
- table: 2
  row: CQL
  task: antmaze-large-diverse
  score: 14.9
- table: 2
  row: VACO
  task: antmaze-umaze
  score: 96.4
  std: 0.6
- table: 2
  row: VACO
  task: antmaze-umaze-diverse
  score: 83.4
  std: 9.4
- table: 2
  row: VACO
  task: antmaze-medium-play
  score: 82.8
  std: 3.8
- table: 2
  row: VACO
  task: antmaze-medium-diverse
  score: 80.8
  std: 8.7
- table: 2
  row: VACO
  task: antmaze-large-play
  score: 63.8
  std: 14.8
- table: 2
  row: VACO
  task: antmaze-large-diverse
  score: 53.2
  std: 17.4
- table: 4
  row: BC
  task: pen-human
  score: 34.4
- table: 4
  row: BC
  task: pen-cloned
  score: 56.9
- table: 4
  row: BC
  task: pen-expert
  score: 85.1
- table: 4
  row: BC
  task: door-human
  score: 0.5
- table: 4
  row: BC
  task: door-cloned
  score: -0.1
- table: 4
  row: BC
  task: door-expert
  score: 34.9
- table: 4
  row: BC
  task: hammer-human
  score: 1.5
- table: 4
  row: BC
  task: hammer-cloned
  score: 0.8
- table: 4
  row: BC
  task: hammer-expert
  score: 125.6
- table: 4
  row: BC
  task: relocate-human
  score: 0.0
- table: 4
  row: BC
  task: relocate-cloned
  score: -0.1
- table: 4
  row: BC
  task: relocate-expert
  score: 101.3
- table: 4
  row: TD3+BC
  task: pen-human
  score: 81.8
  std: 14.9
- table: 4
  row: TD3+BC
  task: pen-cloned
  score: 61.4
  std: 19.3
- table: 4
  row: TD3+BC
  task: pen-expert
  score: 146.0
  std: 7.3
- table: 4
  row: TD3+BC
  task: door-human
  score: -0.1
  std: 0.0
- table: 4
  row: TD3+BC
  task: door-cloned
  score: 0.1
  std: 0.6
- table: 4
  row: TD3+BC
  task: door-expert
  score: 84.6
  std: 44.5
- table: 4
  row: TD3+BC
  task: hammer-human
  score: 0.4
  std: 0.4
- table: 4
  row: TD3+BC
  task: hammer-cloned
  score: 0.8
  std: 0.7
- table: 4
  row: TD3+BC
  task: hammer-expert
  score: 117.0
  std: 30.9
- table: 4
  row: TD3+BC
  task: relocate-human
  score: -0.2
  std: 0.0
- table: 4
  row: TD3+BC
  task: relocate-cloned
  score: -0.1
  std: 0.1
- table: 4
  row: TD3+BC
  task: relocate-expert
  score: 107.3
  std: 1.6
- table: 4
  row: IQL
  task: pen-human
  score: 81.5
  std: 17.5
- table: 4
  row: IQL
  task: pen-cloned
  score: 77.2
  std: 17.7
- table: 4
  row: IQL
  task: pen-expert
  score: 133.6
  std: 16.0
- table: 4
  row: IQL
  task: door-human
  score: 3.1
  std: 2.0
- table: 4
  row: IQL
  task: door-cloned
  score: 0.8
  std: 1.0
- table: 4
  row: IQL
  task: door-expert
  score: 105.3
  std: 2.8
- table: 4
  row: IQL
  task: hammer-human
  score: 2.5
  std: 1.9
- table: 4
  row: IQL
  task: hammer-cloned
  score: 1.1
  std: 0.5
- table: 4
  row: IQL
  task: hammer-expert
  score: 129.6
  std: 0.5
- table: 4
  row: IQL
  task: relocate-human
  score: 0.1
  std: 0.1
- table: 4
  row: IQL
  task: relocate-cloned
  score: 0.2
  std: 0.4
- table: 4
  row: IQL
  task: relocate-expert
  score: 106.5
  std: 2.5
- table: 4
  row: CQL
  task: pen-human
  score: 37.5
- table: 4
  row: CQL
  task: pen-cloned
  score: 39.2
- table: 4
  row: CQL
  task: pen-expert
  score: 107.0
- table: 4
  row: CQL
  task: door-human
  score: 9.9
- table: 4
  row: CQL
  task: door-cloned
  score: 0.4
- table: 4
  row: CQL
  task: door-expert
  score: 101.5
- table: 4
  row: CQL
  task: hammer-human
  score: 4.4
- table: 4
  row: CQL
  task: hammer-cloned
  score: 2.1
- table: 4
  row: CQL
  task: hammer-expert
  score: 86.7
- table: 4
  row: CQL
  task: relocate-human
  score: 0.2
- table: 4
  row: CQL
  task: relocate-cloned
  score: -0.1
- table: 4
  row: CQL
  task: relocate-expert
  score: 95.0
- table: 4
  row: VACO
  task: pen-human
  score: 106.0
  std: 11.4
- table: 4
  row: VACO
  task: pen-cloned
  score: 98.3
  std: 15.8
- table: 4
  row: VACO
  task: pen-expert
  score: 144.8
  std: 4.8
- table: 4
  row: VACO
  task: door-human
  score: 6.1
  std: 3.8
- table: 4
  row: VACO
  task: door-cloned
  score: 1.6
  std: 1.5
- table: 4
  row: VACO
  task: door-expert
  score: 104.7
  std: 1.0
- table: 4
  row: VACO
  task: hammer-human
  score: 1.8
  std: 0.9
- table: 4
  row: VACO
  task: hammer-cloned
  score: 2.5
  std: 1.9
- table: 4
  row: VACO
  task: hammer-expert
  score: 127.0
  std: 0.4
- table: 4
  row: VACO
  task: relocate-human
  score: 0.6
  std: 0.4
- table: 4
  row: VACO
  task: relocate-cloned
  score: 0.1
  std: 0.1
- table: 4
  row: VACO
  task: relocate-expert
  score: 107.3
  std: 3.0
- table: 5
  row: BC
  task: kitchen-complete
  score: 65.0
- table: 5
  row: BC
  task: kitchen-partial
  score: 38.0
- table: 5
  row: BC
  task: kitchen-mixed
  score: 51.5
- table: 5
  row: CQL
  task: kitchen-complete
  score: 43.8
- table: 5
  row: CQL
  task: kitchen-partial
  score: 49.8
- table: 5
  row: CQL
  task: kitchen-mixed
  score: 51.0
- table: 5
  row: IQL
  task: kitchen-complete
  score: 62.5
- table: 5
  row: IQL
  task: kitchen-partial
  score: 46.3
- table: 5
  row: IQL
  task: kitchen-mixed
  score: 51.0
- table: 5
  row: VACO
  task: kitchen-complete
  score: 60.0
- table: 5
  row: VACO
  task: kitchen-partial
  score: 52.5
- table: 5
  row: VACO
  task: kitchen-mixed
  score: 57.5
- table: 6
  row: Offline DV2
  task: walker-walk-medium
  score: 34.1
  std: 19.7
- table: 6
  row: DrQ+BC
  task: walker-walk-medium
  score: 46.8
  std: 2.3
- table: 6
  row: CQL
  task: walker-walk-medium
  score: 14.8
  std: 16.1
- table: 6
  row: BC
  task: walker-walk-medium
  score: 40.9
  std: 3.1
- table: 6
  row: LOMPO
  task: walker-walk-medium
  score: 43.4
  std: 11.1
- table: 6
  row: VACO
  task: walker-walk-medium
  score: 53.8
  std: 1.8
- table: 6
  row: Offline DV2
  task: walker-walk-expert
  score: 4.8
  std: 0.6
- table: 6
  row: DrQ+BC
  task: walker-walk-expert
  score: 68.4
  std: 7.5
- table: 6
  row: CQL
  task: walker-walk-expert
  score: 89.6
  std: 6.0
- table: 6
  row: BC
  task: walker-walk-expert
  score: 91.5
  std: 3.9
- table: 6
  row: LOMPO
  task: walker-walk-expert
  score: 5.3
  std: 7.7
- table: 6
  row: VACO
  task: walker-walk-expert
  score: 92.4
  std: 3.7
- table: 6
  row: Offline DV2
  task: cheetah-run-medium
  score: 17.2
  std: 3.5
- table: 6
  row: DrQ+BC
  task: cheetah-run-medium
  score: 53.0
  std: 3.0
- table: 6
  row: CQL
  task: cheetah-run-medium
  score: 40.9
  std: 5.1
- table: 6
  row: BC
  task: cheetah-run-medium
  score: 51.6
  std: 1.4
- table: 6
  row: LOMPO
  task: cheetah-run-medium
  score: 16.4
  std: 8.3
- table: 6
  row: VACO
  task: cheetah-run-medium
  score: 53.7
  std: 0.6
- table: 6
  row: Offline DV2
  task: cheetah-run-expert
  score: 10.9
  std: 3.2
- table: 6
  row: DrQ+BC
  task: cheetah-run-expert
  score: 34.5
  std: 8.3
- table: 6
  row: CQL
  task: cheetah-run-expert
  score: 61.5
  std: 4.3
- table: 6
  row: BC
  task: cheetah-run-expert
  score: 67.4
  std: 6.8
- table: 6
  row: LOMPO
  task: cheetah-run-expert
  score: 14.0
  std: 3.8
- table: 6
  row: VACO
  task: cheetah-run-expert
  score: 75.8
  std: 6.5
- table: 6
  row: Offline DV2
  task: humanoid-walk-medium
  score: 0.2
  std: 0.1
- table: 6
  row: DrQ+BC
  task: humanoid-walk-medium
  score: 6.2
  std: 2.4
- table: 6
  row: CQL
  task: humanoid-walk-medium
  score: 0.1
  std: 0.0
- table: 6
  row: BC
  task: humanoid-walk-medium
  score: 13.5
  std: 4.1
- table: 6
  row: LOMPO
  task: humanoid-walk-medium
  score: 0.1
  std: 0.0
- table: 6
  row: VACO
  task: humanoid-walk-medium
  score: 15.3
  std: 2.2
- table: 6
  row: Offline DV2
  task: humanoid-walk-expert
  score: 0.2
  std: 0.1
- table: 6
  row: DrQ+BC
  task: humanoid-walk-expert
  score: 2.7
  std: 0.9
- table: 6
  row: CQL
  task: humanoid-walk-expert
  score: 1.6
  std: 0.5
- table: 6
  row: BC
  task: humanoid-walk-expert
  score: 6.1
  std: 3.7
- table: 6
  row: LOMPO
  task: humanoid-walk-expert
  score: 0.1
  std: 0.0
- table: 6
  row: VACO
  task: humanoid-walk-expert
  score: 4.3
  std: 0.8

"""Recording datasets: everything that runs a policy in an environment to make data.

`record` steps a policy through a Gymnasium environment into D4RL-layout arrays (the random
tier, or any exported policy); `sac` trains the behaviour policies online and keeps their
snapshots, as D4RL's were made; `zoo` holds the shipped SAC snapshots and rebuilds D4RL's
tiers from them offline; `ports` re-records AntMaze, Adroit and Kitchen as Minari's ports
of D4RL lay them out; `pixels` renders DeepMind Control tasks into V-D4RL's layout. It sits
above the readers (`vaco.data`) and evaluation (`vaco.evaluate`), which never import it.
"""

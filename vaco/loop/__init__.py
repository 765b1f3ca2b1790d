"""The training loop and everything a run is made of: `run` (a run's settings resolved into
its dataset, algorithm and evaluation; its directory's files; the compiled chunk of updates),
`train` (the one loop: compile, run a chunk, log, evaluate, checkpoint; and ``train()``),
`parallel` and `worker` (seeds in single-threaded processes, one per core), `tuning`
(``hypergradient=auto``'s timing), `logs` (metrics.jsonl and TensorBoard), `diagnostics`
(critic calibration, tier weight shares, the ESS warning) and `plots` (the learning curves).
Checkpoints are `vaco.checkpoint`'s plain format, which recording uses too."""

"""Throughput of every algorithm's update at Hopper sizes, through the training loop's own
compiled chunk (`vaco.train.make_chunk`: a `lax.scan` of updates, `vmap`-ed over seeds).

Hopper sizes: obs 11, act 3, batch 256, 256 hidden units, a synthetic 100k-transition dataset
(update cost does not depend on the data's values). For each algorithm and 1, 2 and 5 seeds:
updates/s per seed and in total (median of several timed chunks), FLOPs per update from
XLA's cost analysis, achieved GFLOP/s as a fraction of a float32 matmul ceiling measured in
the same run. Also: one process with all seeds under vmap against one single-threaded process
per core, and the time of 10 Hopper-v5 evaluation episodes of 1000 steps.

    python -m benchmarks.throughput            # writes benchmarks/results/throughput-<machine>.json
    python -m benchmarks.throughput --quick    # fewer repetitions
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks.common import write_result
from vaco.algos import make_algorithm
from vaco.data.sampling import Batch
from vaco.provenance import machine_id
from vaco.run import Carry
from vaco.train import make_chunk

OBS, ACT, BATCH, N_DATA, CHUNK = 11, 3, 256, 100_000, 100

# (label, algorithm, overrides, phase index): the phase whose update is timed.
CASES = [
    ("bc", "bc", {}, 0),
    ("td3bc", "td3bc", {}, 0),
    ("td3", "td3", {}, 0),
    ("iql", "iql", {}, 0),
    ("iql-value-phase", "vaco", {}, 0),
    ("bc-awr (policy phase)", "bc-awr", {}, 1),
    ("vaco bi-level, closed-form", "vaco", {"hypergradient": "closed-form"}, 1),
    ("vaco bi-level, autodiff", "vaco", {"hypergradient": "autodiff"}, 1),
    ("vaco-alg2 (value + bi-level), autodiff", "vaco-alg2", {"hypergradient": "autodiff"}, 0),
]


def synthetic_data(key: jax.Array) -> Batch:
    k = jax.random.split(key, 4)
    obs = jax.random.normal(k[0], (N_DATA, OBS))
    return Batch(
        obs,
        jnp.tanh(jax.random.normal(k[1], (N_DATA, ACT))),
        jax.random.normal(k[2], (N_DATA,)),
        obs + 0.1 * jax.random.normal(k[3], (N_DATA, OBS)),
        jnp.zeros(N_DATA),
    )


def update_flops(update: object, state: object, data: Batch) -> float:
    """FLOPs of one update of one seed, from XLA's cost analysis of that update alone (the
    analysis of a scan counts its body once, whatever the trip count)."""
    batch = Batch(*(x[:BATCH] for x in data))
    compiled = jax.jit(update).lower(state, batch, jax.random.PRNGKey(0)).compile()
    cost = compiled.cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost
    return float(cost.get("flops", float("nan")))


def time_case(
    algo_name: str, overrides: dict, phase_index: int, n_seeds: int, reps: int, chunk: int = CHUNK
) -> dict:
    algo = make_algorithm(algo_name, OBS, ACT, overrides)
    phase = algo.phases(10 * chunk)[phase_index]
    keys = jax.vmap(jax.random.split)(jnp.stack([jax.random.PRNGKey(s) for s in range(n_seeds)]))
    carry = Carry(jax.vmap(algo.init)(keys[:, 0]), keys[:, 1])
    data = synthetic_data(jax.random.PRNGKey(123))
    compiled = make_chunk(phase.update, chunk, BATCH, n_seeds).lower(carry, data).compile()
    flops = update_flops(phase.update, jax.tree_util.tree_map(lambda x: x[0], carry.state), data)
    carry, _ = compiled(carry, data)  # warm-up
    jax.block_until_ready(carry)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        carry, metrics = compiled(carry, data)
        jax.block_until_ready(metrics)
        times.append(time.perf_counter() - t0)
    per_seed = chunk / float(np.median(times))
    return {
        "seeds": n_seeds,
        "updates_per_s_per_seed": per_seed,
        "updates_per_s_total": per_seed * n_seeds,
        "flops_per_update": flops,
        "gflops_achieved": flops * per_seed * n_seeds / 1e9,
    }


def matmul_ceiling(reps: int) -> float:
    """float32 GFLOP/s of a 1024x1024 matmul chain inside one scan (median of reps)."""
    n, steps = 1024, 20
    a = jax.random.normal(jax.random.PRNGKey(0), (n, n)) / np.sqrt(n)

    @jax.jit
    def chain(x: jax.Array) -> jax.Array:
        return jax.lax.fori_loop(0, steps, lambda _, y: jnp.tanh(y @ a), x)

    x = jax.random.normal(jax.random.PRNGKey(1), (n, n))
    jax.block_until_ready(chain(x))
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        jax.block_until_ready(chain(x))
        times.append(time.perf_counter() - t0)
    return 2 * n**3 * steps / float(np.median(times)) / 1e9


def eval_time(episodes: int = 10) -> dict:
    """10 Hopper-v5 episodes of a (random-init) policy, kept alive for the full 1000 steps."""
    from vaco.evaluate import evaluate
    from vaco.nets import Policy

    net = Policy((256, 256), ACT)
    params = net.init(jax.random.PRNGKey(0), jnp.zeros((1, OBS)))
    act = jax.jit(lambda o: net.apply(params, o))
    evaluate(
        lambda o: np.asarray(act(o)),
        "Hopper-v5",
        [0],
        1,
        max_steps=5,
        env_kwargs={"terminate_when_unhealthy": False},
    )
    t0 = time.perf_counter()
    evaluate(
        lambda o: np.asarray(act(o)),
        "Hopper-v5",
        [0],
        episodes,
        env_kwargs={"terminate_when_unhealthy": False},
    )
    return {"episodes": episodes, "steps_per_episode": 1000, "seconds": time.perf_counter() - t0}


WORKER = """
import os, sys, time, json
import jax
sys.path.insert(0, {root!r})
from benchmarks.throughput import time_case
print(json.dumps(time_case({algo!r}, {{}}, {phase}, 1, {reps})))
"""


def processes_vs_vmap(algo: str, phase: int, reps: int) -> dict:
    """Total updates/s for 2 seeds: one process (vmap, all threads) vs 2 single-thread processes."""
    vmapped = time_case(algo, {}, phase, 2, reps)["updates_per_s_total"]
    root = str(Path(__file__).resolve().parent.parent)
    env = dict(
        os.environ, XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
    )
    procs = []
    for core in range(2):
        cmd = [
            "taskset",
            "-c",
            str(core % (os.cpu_count() or 1)),
            sys.executable,
            "-c",
            WORKER.format(root=root, algo=algo, phase=phase, reps=reps),
        ]
        procs.append(subprocess.Popen(cmd, stdout=subprocess.PIPE, env=env, text=True))
    outs = [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in procs]
    separate = sum(o["updates_per_s_total"] for o in outs)
    return {
        "algo": algo,
        "vmap_2_seeds_total": vmapped,
        "processes_2x1_total": separate,
        "processes_over_vmap": separate / vmapped,
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", default="1,2,5")
    args = parser.parse_args()
    reps = 3 if args.quick else 7
    ceiling = matmul_ceiling(reps)
    print(f"float32 matmul ceiling: {ceiling:.1f} GFLOP/s ({jax.default_backend()})", flush=True)
    rows = []
    for label, algo, overrides, phase in CASES:
        for n_seeds in (int(s) for s in args.seeds.split(",")):
            row = {"case": label, **time_case(algo, overrides, phase, n_seeds, reps)}
            row["fraction_of_ceiling"] = row["gflops_achieved"] / ceiling
            rows.append(row)
            print(
                f"{label:<30} seeds {n_seeds}: {row['updates_per_s_per_seed']:8.1f} upd/s/seed "
                f"{row['updates_per_s_total']:8.1f} total  {row['flops_per_update'] / 1e6:7.1f} MFLOP/upd  "
                f"{row['gflops_achieved']:6.1f} GFLOP/s ({100 * row['fraction_of_ceiling']:.0f}% of ceiling)",
                flush=True,
            )
    parallel = []
    if jax.default_backend() == "cpu" and (os.cpu_count() or 1) >= 2:
        for algo, phase in (("iql", 0), ("vaco", 1)):
            parallel.append(processes_vs_vmap(algo, phase, reps))
            p = parallel[-1]
            print(
                f"2 seeds of {algo}: vmap {p['vmap_2_seeds_total']:.1f} upd/s vs 2 processes "
                f"{p['processes_2x1_total']:.1f} upd/s ({p['processes_over_vmap']:.2f}x)",
                flush=True,
            )
    ev = eval_time()
    print(
        f"evaluation: {ev['episodes']} Hopper-v5 episodes x 1000 steps in {ev['seconds']:.2f} s",
        flush=True,
    )
    report = {
        "backend": jax.default_backend(),
        "devices": [str(d) for d in jax.devices()],
        "sizes": {"obs": OBS, "act": ACT, "batch": BATCH, "hidden": 256},
        "chunk": CHUNK,
        "reps": reps,
        "matmul_ceiling_gflops": ceiling,
        "rows": rows,
        "parallel_modes": parallel,
        "eval": ev,
    }
    write_result(f"throughput-{machine_id()}", report)


if __name__ == "__main__":
    main()

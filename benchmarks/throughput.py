"""Throughput of every algorithm's update at Hopper sizes, through the training loop's own
compiled chunk (`vaco.loop.run.make_chunk`: a `lax.scan` of updates, `vmap`-ed over seeds).

Hopper sizes: obs 11, act 3, batch 256, 256 hidden units, a synthetic 100k-transition dataset
(update cost does not depend on the data's values). For each algorithm and 1, 2 and 5 seeds:
updates/s per seed and in total, FLOPs per update from XLA's cost analysis, achieved GFLOP/s
as a fraction of two float32 matmul ceilings (XLA's and NumPy's BLAS), and the ratio to a
PyTorch eager IQL step in CORL's layout (`benchmarks.peers`, when PyTorch is installed).
Every case is compiled once; the passes are interleaved (each pass times both ceilings,
every case and the PyTorch step once) and the figures are medians over the passes. Also: one process with all seeds under vmap against one single-threaded process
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
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks.common import write_result
from vaco.algos import make_algorithm
from vaco.data.sampling import Batch
from vaco.loop.run import Carry, make_chunk
from vaco.provenance import machine_id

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
    ("vaco-alg2 (value + bi-level), closed-form", "vaco-alg2", {"hypergradient": "closed-form"}, 0),
    ("vaco-alg2 (value + bi-level), autodiff", "vaco-alg2", {"hypergradient": "autodiff"}, 0),
]


def synthetic_data(
    key: jax.Array, obs_dim: int = OBS, act_dim: int = ACT, n_data: int = N_DATA
) -> Batch:
    k = jax.random.split(key, 4)
    obs = jax.random.normal(k[0], (n_data, obs_dim))
    return Batch(
        obs,
        jnp.tanh(jax.random.normal(k[1], (n_data, act_dim))),
        jax.random.normal(k[2], (n_data,)),
        obs + 0.1 * jax.random.normal(k[3], (n_data, obs_dim)),
        jnp.zeros(n_data),
    )


def update_flops(update: object, state: object, data: Batch) -> float:
    """FLOPs of one update of one seed, from XLA's cost analysis of that update alone (the
    analysis of a scan counts its body once, whatever the trip count)."""
    batch = Batch(*(x[:BATCH] for x in data))
    compiled = jax.jit(update).lower(state, batch, jax.random.PRNGKey(0)).compile()
    cost = compiled.cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost
    return float(cost.get("flops", float("nan")))


class Case:
    """One phase's update compiled once as a chunk of ``chunk`` updates of ``n_seeds`` seeds,
    at observation and action sizes ``dims``, on ``n_data`` synthetic transitions; `timed`
    runs one chunk and returns its seconds (so that callers can interleave cases)."""

    def __init__(
        self,
        algo_name: str,
        overrides: dict,
        phase_index: int,
        n_seeds: int,
        chunk: int = CHUNK,
        dims: tuple[int, int] = (OBS, ACT),
        n_data: int = N_DATA,
    ) -> None:
        algo = make_algorithm(algo_name, *dims, overrides)
        phase = algo.phases(10 * chunk)[phase_index]
        seeds = jnp.stack([jax.random.PRNGKey(s) for s in range(n_seeds)])
        keys = jax.vmap(jax.random.split)(seeds)
        self.carry = Carry(jax.vmap(algo.init)(keys[:, 0]), keys[:, 1])
        self.data = synthetic_data(jax.random.PRNGKey(123), *dims, n_data=n_data)
        self.compiled = (
            make_chunk(phase.update, chunk, BATCH, n_seeds).lower(self.carry, self.data).compile()
        )
        one = jax.tree_util.tree_map(lambda x: x[0], self.carry.state)
        self.flops = update_flops(phase.update, one, self.data)
        self.n_seeds, self.chunk = n_seeds, chunk
        self.timed()  # warm-up

    def timed(self) -> float:
        t0 = time.perf_counter()
        self.carry, metrics = self.compiled(self.carry, self.data)
        jax.block_until_ready(metrics)
        return time.perf_counter() - t0

    def summary(self, times: list[float]) -> dict:
        per_seed = self.chunk / float(np.median(times))
        return {
            "seeds": self.n_seeds,
            "updates_per_s_per_seed": per_seed,
            "updates_per_s_total": per_seed * self.n_seeds,
            "flops_per_update": self.flops,
            "gflops_achieved": self.flops * per_seed * self.n_seeds / 1e9,
        }


def time_case(
    algo_name: str,
    overrides: dict,
    phase_index: int,
    n_seeds: int,
    reps: int,
    chunk: int = CHUNK,
    dims: tuple[int, int] = (OBS, ACT),
    n_data: int = N_DATA,
) -> dict:
    """Updates/s of one phase's update (median of ``reps`` chunks; see `Case`)."""
    case = Case(algo_name, overrides, phase_index, n_seeds, chunk, dims, n_data)
    return case.summary([case.timed() for _ in range(reps)])


def matmul_ceiling(reps: int, dtype: Any = jnp.float32) -> float:
    """XLA's GFLOP/s on a chain of 1024x1024 matmuls in one compiled loop (median of reps),
    in float32 unless ``dtype`` says otherwise."""
    n, steps = 1024, 20
    a = (jax.random.normal(jax.random.PRNGKey(0), (n, n)) / np.sqrt(n)).astype(dtype)

    @jax.jit
    def chain(x: jax.Array) -> jax.Array:
        return jax.lax.fori_loop(0, steps, lambda _, y: jnp.tanh(y @ a), x)

    x = jax.random.normal(jax.random.PRNGKey(1), (n, n)).astype(dtype)
    return 2 * n**3 * steps / median_seconds(lambda: jax.block_until_ready(chain(x)), reps) / 1e9


def median_seconds(call: Any, reps: int) -> float:
    """Median seconds of ``reps`` calls of ``call``, after one untimed warm-up call."""
    call()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def numpy_matmul_ceiling(reps: int, n: int = 2048) -> float:
    """float32 GFLOP/s of one large NumPy matmul (the BLAS NumPy links: the MKL-class
    ceiling of this CPU, outside XLA)."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal((n, n), dtype=np.float32)
    b = rng.standard_normal((n, n), dtype=np.float32)
    return 2 * n**3 / median_seconds(lambda: a @ b, reps) / 1e9


def shape_ceilings(reps: int, n: int = BATCH, width: int = 256) -> tuple[float, float]:
    """float32 GFLOP/s at the updates' own matmul shape, ``(batch x width) @ (width x width)``
    (256 x 256 x 256 at Hopper's sizes: most of every update's FLOPs): NumPy's BLAS on one
    product at a time, and XLA on a chain of them in one compiled loop (medians of reps).
    These are what the updates could reach if their matmuls were all they did."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal((n, width), dtype=np.float32)
    w = (rng.standard_normal((width, width)) / np.sqrt(width)).astype(np.float32)
    inner = 200

    def products() -> None:
        for _ in range(inner):
            a @ w

    blas = median_seconds(products, reps)
    ws = [jnp.asarray(np.roll(w, k, axis=0)) for k in range(4)]

    @jax.jit
    def chain(x: jax.Array) -> jax.Array:
        def body(y: jax.Array, _: None) -> tuple[jax.Array, None]:
            for m in ws:
                y = jnp.maximum(y @ m, 0.0) + 1e-3
            return y, None

        return jax.lax.scan(body, x, None, length=inner // 4)[0]

    x = jnp.asarray(a)
    xla = median_seconds(lambda: jax.block_until_ready(chain(x)), reps)
    flops = 2 * n * width * width * inner
    return flops / blas / 1e9, flops / xla / 1e9


def op_time_shares(case: Case, chunks: int = 3) -> dict | None:
    """Where one case's time goes, from a JAX profiler trace of ``chunks`` chunks: XLA's
    per-thunk times summed over threads, split into matmul kernels (``dot`` thunks and the
    YNNPACK dot fusions XLA:CPU emits for them) and everything else. None when the trace
    has no thunk events (another backend or JAX version)."""
    import gzip
    import re
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        jax.profiler.start_trace(tmp, create_perfetto_trace=True)
        wall = sum(case.timed() for _ in range(chunks))
        jax.profiler.stop_trace()
        traces = sorted(Path(tmp).rglob("*.trace.json.gz"))
        if not traces:
            return None
        with gzip.open(traces[-1]) as f:
            events = json.load(f)["traceEvents"]
    wrappers = ("ThunkExecutor", "$", "SlinkyThreadPool", "PjitFunction", "end:")
    times: dict[str, float] = {}
    for e in events:
        name = e.get("name", "")
        if e.get("ph") != "X" or name.startswith(wrappers):
            continue
        kind = re.sub(r"[.\d]+$", "", name)
        times[kind] = times.get(kind, 0.0) + e["dur"] * 1e-6
    if not times:
        return None
    updates = chunks * case.chunk
    matmul = sum(v for k, v in times.items() if k in ("dot", "ynn_fusion"))
    total = sum(times.values())
    top = sorted(times.items(), key=lambda kv: -kv[1])[:8]
    return {
        "wall_ms_per_update_traced": 1e3 * wall / updates,
        "op_ms_per_update": 1e3 * total / updates,
        "matmul_ms_per_update": 1e3 * matmul / updates,
        "matmul_share": matmul / total,
        "top_ops_ms_per_update": {k: 1e3 * v / updates for k, v in top},
    }


def scaling_with_seeds(reps: int, seeds: tuple[int, ...] = (1, 2, 5, 10)) -> list[dict]:
    """Updates/s of IQL and the VACO bi-level step under vmap against the number of seeds."""
    rows = []
    for label, algo, phase in (("iql", "iql", 0), ("vaco bi-level", "vaco", 1)):
        for n in seeds:
            row = time_case(algo, {}, phase, n, reps)
            rows.append({"case": label, "seeds": n, **row})
            print(f"{label:<14} {n:>2} seeds: {row['updates_per_s_total']:8.1f} upd/s in total, "
                  f"{row['updates_per_s_per_seed']:7.1f} per seed", flush=True)  # fmt: skip
    return rows


def scaling_with_data(reps: int, sizes: tuple[int, ...] = (100_000, 1_000_000, 2_000_000)) -> list:
    """IQL updates/s (1 seed) against the dataset's size: sampling must stay flat."""
    rows = []
    for n in sizes:
        row = time_case("iql", {}, 0, 1, reps, n_data=n)
        rows.append({"transitions": n, **row})
        print(f"iql on {n:>9} transitions: {row['updates_per_s_per_seed']:8.1f} upd/s", flush=True)
    return rows


MEMORY_WORKER = """
import json, sys
sys.path.insert(0, {root!r})
def high_water_mb():  # VmHWM starts afresh with the new program (ru_maxrss survives exec)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
from benchmarks.throughput import time_case
before = high_water_mb()
row = time_case({algo!r}, {{}}, {phase}, {seeds}, 1, n_data={n_data})
print(json.dumps({{"peak_rss_mb": high_water_mb(), "rss_after_imports_mb": before, **row}}))
"""


def peak_memory(algo: str, phase: int, seeds: int, n_data: int) -> dict:
    """Peak resident memory (Linux's VmHWM) of a fresh process that builds ``n_data``
    transitions on the device and runs ``seeds`` seeds of ``algo`` on them."""
    root = str(Path(__file__).resolve().parent.parent)
    code = MEMORY_WORKER.format(root=root, algo=algo, phase=phase, seeds=seeds, n_data=n_data)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    row = json.loads(out.stdout.strip().splitlines()[-1])
    data_mb = n_data * (2 * OBS + ACT + 2) * 4 / 2**20
    return {"algo": algo, "seeds": seeds, "transitions": n_data, "dataset_mb": data_mb, **row}


def eval_time(episodes: int = 10) -> dict:
    """10 Hopper-v5 episodes of a (random-init) policy, kept alive for the full 1000 steps."""
    from vaco.envs.make import make_env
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
    seconds = time.perf_counter() - t0
    envs = [make_env("Hopper-v5", terminate_when_unhealthy=False) for _ in range(episodes)]
    for k, env in enumerate(envs):
        env.reset(seed=k)
    zero = np.zeros(ACT, np.float32)
    t0 = time.perf_counter()
    for _ in range(1000):
        for env in envs:
            env.step(zero)
    env_seconds = time.perf_counter() - t0
    return {
        "episodes": episodes,
        "steps_per_episode": 1000,
        "seconds": seconds,
        "env_seconds": env_seconds,
        "policy_and_rest_seconds": seconds - env_seconds,
    }


TARGETS = {
    # update case: (multiple of the PyTorch IQL step the issue asks for)
    "vaco bi-level, fastest form": 1.9,
    "vaco-alg2, fastest form": 1.3,
    "iql": 1.4 * 122 / 114,  # the 1.4x JAX-CORL, in units of its CORL figure
}


PEER_UPDATES = 100


def _peer_reference() -> Any:
    """The PyTorch IQL step (`benchmarks.peers`) with this machine's thread count, or None
    without PyTorch."""
    from benchmarks import peers

    if not peers.available():
        print("PyTorch not installed: no peer reference (pip install torch)", flush=True)
        return None
    threads = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 2
    return peers.CorlStyleIQL(threads)


def peer_ratios(rows: list[dict], ref: dict | None, ceilings: dict[str, float]) -> dict:
    """vaco's 1-seed updates/s over the PyTorch eager IQL step, both timed in the same
    interleaved passes, and what each target needs: the GFLOP/s it takes at the case's FLOPs,
    as a fraction of every measured ceiling. No ratios without PyTorch."""
    if ref is None:
        return {"reference": None}
    one = {r["case"]: r for r in rows if r["seeds"] == 1}
    ours = dict(one)
    for prefix in ("vaco bi-level", "vaco-alg2"):
        ours[f"{prefix}, fastest form"] = max(
            (r for k, r in one.items() if k.startswith(prefix)),
            key=lambda r: r["updates_per_s_per_seed"],
        )
    ratios = {}
    for case, target in TARGETS.items():
        row = ours[case]
        speed = row["updates_per_s_per_seed"]
        ratio = speed / ref["updates_per_s"]
        needed = target * ref["updates_per_s"] * row["flops_per_update"] / 1e9
        ratios[case] = {
            "updates_per_s": speed,
            "ratio": ratio,
            "target_ratio": target,
            "gflops_achieved": row["gflops_achieved"],
            "gflops_needed": needed,
            "needed_fraction_of": {name: needed / value for name, value in ceilings.items()},
        }
        shares = ", ".join(f"{100 * needed / v:.0f}% of {k}" for k, v in ceilings.items())
        print(f"{case:<40} {speed:7.1f} upd/s = {ratio:.2f}x the PyTorch IQL step "
              f"(target {target:.2f}x: {needed:.0f} GFLOP/s, {shares})", flush=True)  # fmt: skip
    return {"reference": ref, "ratios": ratios}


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
    seeds = [int(x) for x in args.seeds.split(",")]
    cases = {(label, n): Case(algo, overrides, phase, n) for label, algo, overrides, phase in CASES
             for n in seeds}  # fmt: skip
    ref = _peer_reference()
    # every timer once per pass, passes interleaved: the ceilings, each case, the peer
    samples: dict[Any, list[float]] = {key: [] for key in cases}
    xla, numpy_blas, shape_blas, shape_xla, peer = [], [], [], [], []
    for _ in range(reps):
        xla.append(matmul_ceiling(1))
        numpy_blas.append(numpy_matmul_ceiling(1))
        at_shape = shape_ceilings(1)
        shape_blas.append(at_shape[0])
        shape_xla.append(at_shape[1])
        for key, case in cases.items():
            samples[key].append(case.timed())
        if ref is not None:
            peer.append(ref.timed(PEER_UPDATES))
    ceiling, blas = float(np.median(xla)), float(np.median(numpy_blas))
    ceilings = {
        "BLAS 2048^3": blas,
        "XLA 1024^3": ceiling,
        "BLAS 256^3": float(np.median(shape_blas)),
        "XLA 256^3": float(np.median(shape_xla)),
    }
    print("float32 matmul ceilings (GFLOP/s): "
          + ", ".join(f"{k} {v:.1f}" for k, v in ceilings.items()), flush=True)  # fmt: skip
    rows = []
    for (label, n_seeds), case in cases.items():
        row = {"case": label, **case.summary(samples[(label, n_seeds)])}
        row["fraction_of_ceiling"] = row["gflops_achieved"] / ceiling
        row["fraction_of_blas_ceiling"] = row["gflops_achieved"] / blas
        row["fraction_of_shape_ceiling"] = row["gflops_achieved"] / ceilings["XLA 256^3"]
        rows.append(row)
        print(
            f"{label:<30} seeds {n_seeds}: {row['updates_per_s_per_seed']:8.1f} upd/s/seed "
            f"{row['updates_per_s_total']:8.1f} total  {row['flops_per_update'] / 1e6:7.1f} MFLOP/upd  "
            f"{row['gflops_achieved']:6.1f} GFLOP/s ({100 * row['fraction_of_ceiling']:.0f}% of XLA's, "
            f"{100 * row['fraction_of_blas_ceiling']:.0f}% of BLAS's ceiling, "
            f"{100 * row['fraction_of_shape_ceiling']:.0f}% of XLA's at 256^3)",
            flush=True,
        )
    shares = {}
    for label in ("iql", "vaco bi-level, closed-form", "vaco-alg2 (value + bi-level), closed-form"):
        if (label, 1) in cases:
            shares[label] = op_time_shares(cases[(label, 1)])
            got = shares[label]
            if got is not None:
                print(f"{label:<40} traced: {got['op_ms_per_update']:.2f} ms of XLA ops per "
                      f"update (both threads), {100 * got['matmul_share']:.0f}% in matmuls",
                      flush=True)  # fmt: skip
    del cases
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
    evals = [eval_time() for _ in range(reps)]
    timed = ("seconds", "env_seconds", "policy_and_rest_seconds")
    ev = {
        **evals[0],
        **{k: float(np.median([e[k] for e in evals])) for k in timed},
        "samples_seconds": [e["seconds"] for e in evals],
    }
    print(
        f"evaluation: {ev['episodes']:.0f} Hopper-v5 episodes x 1000 steps in {ev['seconds']:.2f} s "
        f"({ev['env_seconds']:.2f} s of it stepping the environments alone; median of {reps}, "
        f"slowest {max(ev['samples_seconds']):.2f} s)",
        flush=True,
    )
    scaling = {
        "seeds": scaling_with_seeds(reps),
        "data": scaling_with_data(reps),
        "memory": [peak_memory("vaco", 1, 5, 2_000_000)],
    }
    m = scaling["memory"][0]
    print(f"peak memory, 2M transitions and 5 VACO seeds: {m['peak_rss_mb']:.0f} MB "
          f"(the data: {m['dataset_mb']:.0f} MB)", flush=True)  # fmt: skip
    peers = peer_ratios(rows, None if ref is None else ref.summary(PEER_UPDATES, peer), ceilings)
    report = {
        "backend": jax.default_backend(),
        "devices": [str(d) for d in jax.devices()],
        "sizes": {"obs": OBS, "act": ACT, "batch": BATCH, "hidden": 256},
        "chunk": CHUNK,
        "reps": reps,
        "matmul_ceiling_gflops": ceiling,
        "numpy_blas_ceiling_gflops": blas,
        "ceilings_gflops": ceilings,
        "rows": rows,
        "op_time_shares": shares,
        "parallel_modes": parallel,
        "eval": ev,
        "scaling": scaling,
        "peers": peers,
    }
    write_result(f"throughput-{machine_id()}", report)


if __name__ == "__main__":
    main()

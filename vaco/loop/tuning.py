"""Settings chosen by measurement on the machine a run starts on.

``hypergradient="auto"`` (VACO): the two forms of the hypergradient agree to float32 precision
but neither is always faster (`benchmarks/hypergradient.py`: over 5 interleaved passes on a
2-core CPU the closed form won 3 and autodiff 2). So a new run with ``auto`` times both on its
own data, sizes and seeds before training: each form's bi-level update compiled as one chunk
of `TUNE_CHUNK` updates, then `TUNE_REPS` timed calls of each, interleaved; the faster median
wins. The choice replaces ``auto`` in the run's stored options, so a resumed run and every
worker process keep it, and the timings go into ``config.yaml`` (``tuning``), the first rows
of ``metrics.jsonl`` and ``result.json``.

Two fresh runs with ``auto`` may choose differently on a noisy machine, and the forms round
differently, so their numbers can differ; pass ``autodiff`` or ``closed-form`` for runs that
must match bit for bit.
"""

from __future__ import annotations

import sys
import time

import jax
import numpy as np

from vaco.algos import make_config
from vaco.data.sampling import device_data
from vaco.loop.run import Run, make_chunk, resolve_parallel

TUNE_CHUNK = 50
TUNE_REPS = 3
FORMS = ("autodiff", "closed-form")


def wants_tuning(run: Run) -> bool:
    return getattr(run.config, "hypergradient", None) == "auto"


def time_hypergradients(
    run: Run, chunk: int = TUNE_CHUNK, reps: int = TUNE_REPS
) -> dict[str, list[float]]:
    """Updates/s per seed of the policy phase's update with each form, ``reps`` interleaved
    timed calls each, with the run's data, batch size and seeds per program (one in
    processes mode, where each process runs its own seeds)."""
    data = device_data(run.prep.apply(run.dataset))
    carry = run.initial_carry()
    if resolve_parallel(run.run) == "processes":
        carry = jax.tree_util.tree_map(lambda x: x[:1], carry)
    n_seeds = int(jax.tree_util.tree_leaves(carry)[0].shape[0])
    compiled, carries = {}, {}
    for form in FORMS:
        options = {**run.domain_options, **run.run.options, "hypergradient": form}
        algo = run.build_algorithm(make_config(run.run.algo, options))
        update = algo.phases(chunk)[-1].update
        chunk_fn = make_chunk(
            update, chunk, run.config.batch_size, n_seeds, run.sample, run.unroll_chunks
        )
        own = jax.tree_util.tree_map(lambda x: x.copy(), carry)
        compiled[form] = chunk_fn.lower(own, data).compile()
        carries[form], _ = compiled[form](own, data)  # warm-up
    samples: dict[str, list[float]] = {form: [] for form in FORMS}
    for _ in range(reps):
        for form in FORMS:
            t0 = time.perf_counter()
            carries[form], metrics = compiled[form](carries[form], data)
            jax.block_until_ready(metrics)
            samples[form].append(chunk / (time.perf_counter() - t0))
    return samples


def tune(run: Run) -> Run:
    """Resolve ``hypergradient="auto"`` by measurement (see the module docstring)."""
    if not wants_tuning(run):
        return run
    samples = time_hypergradients(run)
    medians = {form: float(np.median(v)) for form, v in samples.items()}
    chosen = max(medians, key=lambda form: medians[form])
    run.tuning = {
        "hypergradient": {
            "asked": "auto",
            "chose": chosen,
            "updates_per_s_per_seed": medians,
            "passes": samples,
            "chunk": TUNE_CHUNK,
        }
    }
    print(
        "vaco: hypergradient=auto chose "
        + chosen
        + " ("
        + ", ".join(f"{f} {medians[f]:.0f} upd/s" for f in FORMS)
        + ")",
        file=sys.stderr,
    )
    return run.with_options({"hypergradient": chosen})


__all__ = ["FORMS", "TUNE_CHUNK", "TUNE_REPS", "time_hypergradients", "tune", "wants_tuning"]

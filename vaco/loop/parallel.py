"""Seeds in single-threaded processes, so that every CPU core trains.

On a small multi-core CPU this beats one multi-threaded process with every seed under
``vmap`` (benchmarks/throughput.py measures both). `assign` spreads the seeds so that no core
idles: as many equal groups as cores, each pinned to its core, when the seeds divide evenly;
otherwise one process per seed, left to the OS scheduler (3 seeds on 2 cores run as three
processes sharing both cores, not as 2 + 1, where one core would idle for half the run).

The parent writes ``worker.yaml`` (the run config with the group's seeds, and the stored
preprocessing) into ``OUT/workers/gN/`` and starts ``python -m vaco.worker OUT/workers/gN
CORE``. The worker runs the training loop over its seeds, checkpointing into its own
directory, and marks that it is done. The parent then merges the checkpoints, metrics and
evaluations into ``OUT``, so the run directory looks exactly as in vmap mode (`vaco eval` and
resume work the same). Workers die with the parent (PR_SET_PDEATHSIG), so a killed run
leaves no stray writers, and ``--resume`` resumes each unfinished worker from its own
checkpoint.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

import jax
import numpy as np
import yaml

from vaco.checkpoint import load_checkpoint, read_progress, save_checkpoint
from vaco.errors import VacoError
from vaco.evaluate import EvalRecord
from vaco.io import write_text
from vaco.loop.logs import read_metrics
from vaco.loop.run import Carry, Progress, Run, RunDir
from vaco.provenance import usable_cores

SINGLE_THREAD_FLAGS = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
UNPINNED = -1


class Worker(NamedTuple):
    dir: RunDir
    seeds: list[int]
    core: int
    """The core it is pinned to, or UNPINNED."""


def start_worker(directory: Path, core: int, *mode: str) -> subprocess.Popen[bytes]:
    """``python -m vaco.worker [MODE] DIR CORE`` with single-threaded XLA, its output
    appended to DIR/worker.log (the one way `vaco.loop.parallel` and `vaco.sweep` start workers)."""
    flags = (os.environ.get("XLA_FLAGS", "") + " " + SINGLE_THREAD_FLAGS).strip()
    with (directory / "worker.log").open("a", encoding="utf-8") as log:
        return subprocess.Popen(
            [sys.executable, "-m", "vaco.worker", *mode, str(directory), str(core)],
            env=dict(os.environ, XLA_FLAGS=flags),
            stdout=log,
            stderr=subprocess.STDOUT,
        )


def exited(running: dict[Any, subprocess.Popen[bytes]], poll_s: float = 0.2) -> dict[Any, int]:
    """Wait ``poll_s``; then the processes of ``running`` that have exited, with their exit
    codes, taken out of ``running`` (the one way vaco waits on its worker processes)."""
    time.sleep(poll_s)
    done = {key: code for key, proc in running.items() if (code := proc.poll()) is not None}
    for key in done:
        del running[key]
    return done


def worker_error(directory: Path, default: str) -> str:
    """The last line a failed worker wrote to DIR/worker.log, without its ``vaco: error:``."""
    lines = (directory / "worker.log").read_text(encoding="utf-8").strip().splitlines()
    return lines[-1].removeprefix("vaco: error: ") if lines else default


def slot_cores(slots: int, available: list[int]) -> list[int]:
    """The core each of ``slots`` worker processes is pinned to: one each when they fill the
    machine, else none (UNPINNED). Processes that fill only part of it are left to the
    scheduler: pinned from the first core, two runs side by side (two sweeps of one worker
    each) shared core 0 while core 1 idled."""
    return list(available) if slots == len(available) else [UNPINNED] * slots


def assign(seeds: list[int], available: list[int]) -> list[tuple[list[int], int]]:
    """(seed group, core) per process: even groups, one pinned to each core, when the seeds
    divide evenly among the cores; else one unpinned process per seed."""
    n = len(available)
    if len(seeds) % n == 0:  # n processes fill the machine: one pinned to each core
        return [(seeds[i::n], available[i]) for i in range(n)]
    return [([s], UNPINNED) for s in seeds]


def worker_spec(run: Run, out: RunDir, seeds: list[int]) -> dict[str, Any]:
    config = {
        **run.run.to_dict(),
        "seeds": seeds,
        "parallel": "vmap",
        "tensorboard_dir": run.run.tensorboard_dir or str(out.tensorboard.resolve()),
    }
    return {
        "run": config,
        "preprocessing": run.prep.to_dict(),
        "domain_options": run.domain_options,
        "tuning": run.tuning,
    }


def _stored_workers(out: RunDir) -> list[Worker]:
    """The workers of an interrupted run, with their seed groups as first assigned (a resumed
    run keeps its groups even on a machine with other cores)."""
    specs = sorted(out.root.glob("workers/g*/worker.yaml"), key=lambda p: int(p.parent.name[1:]))
    groups = [yaml.safe_load(p.read_text(encoding="utf-8"))["run"]["seeds"] for p in specs]
    available = usable_cores()
    pinned = len(groups) <= len(available) and all(len(g) == len(groups[0]) for g in groups)
    return [
        Worker(RunDir(p.parent), g, available[i] if pinned else UNPINNED)
        for i, (p, g) in enumerate(zip(specs, groups, strict=True))
    ]


def train_in_processes(
    run: Run, out: RunDir, resume: bool, progress_bar: bool
) -> tuple[Any, Progress]:
    workers = _stored_workers(out) if resume else []
    if not workers:
        workers = [
            Worker(out.worker(i), group, core)
            for i, (group, core) in enumerate(assign(run.seeds, usable_cores()))
        ]
        for w in workers:
            spec = yaml.safe_dump(worker_spec(run, out, w.seeds), sort_keys=False)
            write_text(w.dir.worker_spec, spec)
    procs = [None if w.dir.done.exists() else start_worker(w.dir.root, w.core) for w in workers]
    _watch(procs, workers, run, progress_bar)
    return _merge(run, workers, out)


def _merge(run: Run, workers: list[Worker], out: RunDir) -> tuple[Any, Progress]:
    """The workers' checkpoints, evaluations and metrics as one run, in the run's seed order."""
    template = run.initial_carry()
    carries, progresses = [], []
    for w in workers:
        k = len(w.seeds)
        sub = jax.tree_util.tree_map(lambda x, k=k: x[:k], template)
        carry, stored = load_checkpoint(w.dir.checkpoint, sub)
        carries.append(carry)
        progresses.append(Progress.from_dict(stored))
    order = [s for w in workers for s in w.seeds]
    perm = np.array([order.index(s) for s in run.seeds])
    merged: Carry = jax.tree_util.tree_map(lambda *xs: np.concatenate(xs)[perm], *carries)
    progress = _merge_progress(progresses, perm)
    _merge_metrics([w.dir for w in workers], out)
    save_checkpoint(out.checkpoint, merged, progress.to_dict())
    return merged.state, progress


def _read_progress(wdir: RunDir) -> Progress | None:
    try:
        return Progress.from_dict(read_progress(wdir.checkpoint))
    except VacoError:  # not written yet, or being replaced
        return None


def _show(bar: Any, states: list[Progress | None], phases: list[Any], run: Run, n: int) -> None:
    """Advance the bar to the slowest worker; redraw only when its step changes."""
    known = [p for p in states if p is not None]
    if len(known) < len(states):
        return
    slowest = min(known, key=lambda p: p.global_step)
    if slowest.global_step == bar.n:
        return
    phase = phases[min(slowest.phase, len(phases) - 1)].name
    bar.set_description(f"{phase} ({n} processes)", refresh=False)
    evals = [p.evals[-1] for p in known if p.evals]
    if len(evals) == len(known) and len({e.step for e in evals}) == 1:
        scores = run.scores(np.concatenate([np.asarray(e.returns) for e in evals]))
        if scores is not None:
            bar.set_postfix(score=f"{float(scores.mean()):.1f}", refresh=False)
    bar.update(slowest.global_step - bar.n)


def _watch(procs: list[Any], workers: list[Worker], run: Run, progress_bar: bool) -> None:
    """Wait for the workers; one progress bar for the run: the slowest worker's step and
    phase, and the latest evaluation score over all seeds."""
    phases = run.phases()
    bar = None
    if progress_bar:
        from tqdm import tqdm

        bar = tqdm(
            total=sum(p.steps for p in phases),
            unit="upd",
            dynamic_ncols=True,
            file=sys.stderr,
            desc=f"{phases[0].name} ({len(workers)} processes)",
        )
    running = {i: p for i, p in enumerate(procs) if p is not None}
    try:
        while running:
            failed = [i for i, code in exited(running).items() if code != 0]
            if bar is not None:
                _show(bar, [_read_progress(w.dir) for w in workers], phases, run, len(workers))
            if failed:
                for p in running.values():
                    p.kill()
                wdir = workers[failed[0]].dir.root
                raise VacoError(f"worker {wdir.name} failed: {worker_error(wdir, 'no output')}")
        missing = [w.dir.root.name for w in workers if not w.dir.done.exists()]
        if missing:
            raise VacoError(f"workers {missing} exited without finishing; see worker.log")
    finally:
        if bar is not None:
            bar.close()


def _merge_progress(progresses: list[Progress], perm: np.ndarray) -> Progress:
    evals = []
    for records in zip(*(p.evals for p in progresses), strict=True):
        returns = np.concatenate([np.asarray(r.returns) for r in records])[perm].tolist()
        success = None
        if records[0].success is not None:
            success = np.concatenate([np.asarray(r.success) for r in records])[perm].tolist()
        evals.append(EvalRecord(records[0].step, returns, success))
    first = progresses[0]
    return Progress(
        phase=first.phase,
        phase_step=first.phase_step,
        global_step=first.global_step,
        metrics_offset=0,
        evals=evals,
        train_time=max(p.train_time for p in progresses),
        compile_time=max(p.compile_time for p in progresses),
    )


def _merge_metrics(worker_dirs: list[RunDir], out: RunDir) -> None:
    rows = [row for w in worker_dirs for row in read_metrics(w.metrics)]
    rows.sort(key=lambda r: (r["step"], r["seed"], "phase" not in r))
    write_text(out.metrics, "".join(json.dumps(r) + "\n" for r in rows))

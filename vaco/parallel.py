"""One single-threaded process per CPU core, each training a group of the run's seeds.

On a small multi-core CPU this beats one multi-threaded process with every seed under
``vmap`` (benchmarks/throughput.py measures both). The parent writes a ``worker.yaml`` into
``OUT/workers/gN/``, starts ``python -m vaco._worker OUT/workers/gN CORE``, which pins itself to one core,
and, when all are done, merges their checkpoints, metrics and evaluations into ``OUT`` so
the run directory looks exactly as in vmap mode (`vaco eval` and resume work the same).
Workers die with the parent (PR_SET_PDEATHSIG), so a killed run leaves no stray writers,
and ``--resume`` resumes each unfinished worker from its own checkpoint.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import jax
import numpy as np
import yaml

from vaco.checkpoint import load_checkpoint, save_checkpoint
from vaco.errors import VacoError
from vaco.logs import io_error, read_metrics

SINGLE_THREAD_FLAGS = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"


def _cores() -> list[int]:
    if hasattr(os, "sched_getaffinity"):
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 1))


def _groups(seeds: list[int], n: int) -> list[list[int]]:
    return [g for g in (seeds[i::n] for i in range(n)) if g]


def train_in_processes(
    run: Any, out: Path, resume: bool, progress_bar: bool
) -> tuple[Any, dict[str, Any]]:
    from vaco.train import CHECKPOINT

    cores = _cores()
    groups = _groups(run.seeds, len(cores))
    workers = []
    for i, group in enumerate(groups):
        wdir = out / "workers" / f"g{i}"
        try:
            wdir.mkdir(parents=True, exist_ok=True)
            spec = {
                **run.run.to_dict(),
                "seeds": group,
                "parallel": "vmap",
                "tensorboard_dir": run.run.tensorboard_dir or str(out.resolve() / "tb"),
            }
            (wdir / "worker.yaml").write_text(
                yaml.safe_dump(spec, sort_keys=False), encoding="utf-8"
            )
        except OSError as exc:
            raise io_error(wdir, exc) from exc
        workers.append((wdir, group))
    env = dict(
        os.environ, XLA_FLAGS=(os.environ.get("XLA_FLAGS", "") + " " + SINGLE_THREAD_FLAGS).strip()
    )
    procs: list[subprocess.Popen[bytes] | None] = []
    for i, (wdir, _) in enumerate(workers):
        if (wdir / "result.json").exists():
            procs.append(None)
            continue
        log = (wdir / "worker.log").open("a", encoding="utf-8")
        core = cores[i % len(cores)]
        procs.append(
            subprocess.Popen(
                [sys.executable, "-m", "vaco._worker", str(wdir), str(core)],
                env=env,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        )
    _watch(procs, workers, run, progress_bar)
    template = run.initial_carry()
    states, progresses = [], []
    offset = 0
    for wdir, group in workers:
        lo, hi = offset, offset + len(group)
        sub = jax.tree_util.tree_map(lambda x, lo=lo, hi=hi: x[lo:hi], template)
        carry, progress = load_checkpoint(wdir / CHECKPOINT, sub)
        states.append(carry)
        progresses.append(progress)
        offset += len(group)
    order = [s for _, g in workers for s in g]
    perm = np.array([order.index(s) for s in run.seeds])
    merged = jax.tree_util.tree_map(lambda *xs: np.concatenate(xs)[perm], *states)
    progress = _merge_progress(progresses, perm)
    _merge_metrics([w for w, _ in workers], out)
    save_checkpoint(out / CHECKPOINT, merged, progress)
    return merged["state"], progress


def _read_progress(wdir: Path) -> dict[str, Any] | None:
    from vaco.train import CHECKPOINT

    try:
        with np.load(wdir / CHECKPOINT, allow_pickle=False) as data:
            progress: dict[str, Any] = json.loads(str(data["__progress__"]))
            return progress
    except (OSError, ValueError, KeyError):
        return None


def _show(
    bar: Any, states: list[dict[str, Any] | None], phases: list[Any], run: Any, n: int
) -> None:
    """Advance the bar to the slowest worker; redraw only when its step changes."""
    if not all(states):
        return
    known = [p for p in states if p is not None]
    slowest = min(known, key=lambda p: p["global_step"])
    if slowest["global_step"] == bar.n:
        return
    phase = phases[min(slowest["phase"], len(phases) - 1)].name
    bar.set_description(f"{phase} ({n} processes)", refresh=False)
    evals = [p["evals"][-1] for p in known if p["evals"]]
    if len(evals) == len(known) and len({e["step"] for e in evals}) == 1:
        scores = run.scores(np.concatenate([np.asarray(e["returns"]) for e in evals]))
        if scores is not None:
            bar.set_postfix(score=f"{float(scores.mean()):.1f}", refresh=False)
    bar.update(slowest["global_step"] - bar.n)


def _watch(
    procs: list[Any], workers: list[tuple[Path, list[int]]], run: Any, progress_bar: bool
) -> None:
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
    try:
        while True:
            codes = [p.poll() if p is not None else 0 for p in procs]
            if bar is not None:
                _show(bar, [_read_progress(w) for w, _ in workers], phases, run, len(workers))
            failed = [i for i, c in enumerate(codes) if c not in (None, 0)]
            if failed:
                for p in procs:
                    if p is not None and p.poll() is None:
                        p.kill()
                wdir = workers[failed[0]][0]
                lines = (wdir / "worker.log").read_text(encoding="utf-8").strip().splitlines()
                last = lines[-1] if lines else "no output"
                raise VacoError(f"worker {wdir.name} failed: {last.removeprefix('vaco: error: ')}")
            if all(c == 0 for c in codes):
                return
            time.sleep(0.2)
    finally:
        if bar is not None:
            bar.close()


def _merge_progress(progresses: list[dict[str, Any]], perm: np.ndarray) -> dict[str, Any]:
    evals = []
    for records in zip(*(p["evals"] for p in progresses), strict=True):
        returns = np.concatenate([np.asarray(r["returns"]) for r in records])[perm]
        evals.append({"step": records[0]["step"], "returns": returns.tolist()})
    first = progresses[0]
    return {
        **first,
        "evals": evals,
        "train_time": max(p["train_time"] for p in progresses),
        "compile_time": max(p["compile_time"] for p in progresses),
        "metrics_offset": 0,
    }


def _merge_metrics(worker_dirs: list[Path], out: Path) -> None:
    rows = [row for w in worker_dirs for row in read_metrics(w / "metrics.jsonl")]
    rows.sort(key=lambda r: (r["step"], r["seed"], "phase" not in r))
    tmp = out / ".metrics.jsonl.tmp"
    try:
        tmp.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
        os.replace(tmp, out / "metrics.jsonl")
    except OSError as exc:
        raise io_error(out / "metrics.jsonl", exc) from exc

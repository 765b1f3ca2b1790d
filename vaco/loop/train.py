"""The one training loop, for every algorithm.

`train(config, out)` resolves the run (`vaco.loop.run`), writes its files, and runs the
algorithm's phases in compiled chunks: ``config.chunk`` updates inside one ``lax.scan``,
``vmap``-ed over seeds (or one process per core, `vaco.loop.parallel`). The host sees only chunk
boundaries (`Loop`): it compiles, runs a chunk, checks for NaN/inf, logs, evaluates and
checkpoints. Algorithms never do any of that themselves.

A killed run resumes from its last checkpoint with `train(..., resume=True)` and ends with
the same parameters and scores as an uninterrupted run: the random keys travel in the
checkpoint and chunk boundaries fall at the same steps.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
from pathlib import Path
from typing import Any

import jax
import numpy as np

from vaco.algos.base import Phase
from vaco.checkpoint import load_checkpoint, save_checkpoint
from vaco.data import Batch, Dataset
from vaco.data.sampling import PixelArrays, device_data
from vaco.errors import VacoError
from vaco.export import export_policy
from vaco.io import io_error, write_json
from vaco.loop.diagnostics import Calibration, ESSWatch, TierShares
from vaco.loop.logs import RunLogger
from vaco.loop.plots import plot_run
from vaco.loop.run import (
    Progress,
    Run,
    RunConfig,
    RunDir,
    make_chunk,
    resolve_parallel,
    stored_config,
    stored_run,
    summarize,
)
from vaco.loop.tuning import tune
from vaco.provenance import simulator_versions, stamp
from vaco.results import RunResult


def first_bad(metrics: dict[str, np.ndarray]) -> tuple[int, str] | None:
    """(row, name) of the first non-finite metric in a chunk, if any."""
    first: tuple[int, str] | None = None
    for name, values in metrics.items():
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            row = int(np.argmax(bad))
            if first is None or row < first[0]:
                first = (row, name)
    return first


class Loop:
    """One process's training loop over all of a run's seeds, in named steps:
    `compile`, `run_chunk`, `log`, `evaluate` and `checkpoint`; `run` strings them together."""

    def __init__(self, run: Run, out: RunDir, resume: bool, progress_bar: bool) -> None:
        self.run, self.out = run, out
        self.carry = run.initial_carry()
        self.progress = Progress()
        if resume:
            self.carry, stored = load_checkpoint(out.checkpoint, self.carry)
            self.progress = Progress.from_dict(stored)
        cfg = run.run
        tb = None
        if cfg.tensorboard:
            tb = Path(cfg.tensorboard_dir) if cfg.tensorboard_dir else out.tensorboard
        self.logger = RunLogger(
            out.root,
            run.seeds,
            offset=self.progress.metrics_offset if resume else None,
            tensorboard_dir=tb,
        )
        self.phases = run.phases()
        processed = run.prep.apply(run.dataset)
        self.data = device_data(processed)
        if isinstance(self.data, PixelArrays):
            run.hold_frames_once(self.data.frames)
        algo: Any = run.algo
        # the critic's calibration and the weights' tier shares read state vectors
        self.calibration: Calibration | None = None
        self.shares: TierShares | None = None
        if isinstance(self.data, Batch) and isinstance(processed, Dataset):
            assert isinstance(run.dataset, Dataset)
            if hasattr(algo, "q_values"):
                self.calibration = Calibration(algo, processed, run.config.discount)
            if hasattr(algo, "weights_for"):
                self.shares = TierShares(algo, self.data, run.dataset, run.config.batch_size)
        self.ess_watch = ESSWatch(len(run.seeds))
        if run.tuning and not resume:
            for seed in run.seeds:
                self.logger.record(0, seed, {"tuning": run.tuning})
        self.bar: Any = None
        if progress_bar:
            from tqdm import tqdm

            self.bar = tqdm(
                total=sum(p.steps for p in self.phases),
                initial=self.progress.global_step,
                unit="upd",
                dynamic_ncols=True,
                file=sys.stderr,
            )
        self.compiled: dict[tuple[int, int], Any] = {}

    def compile(self, index: int, n: int) -> Any:
        """The compiled chunk of ``n`` updates of phase ``index`` (cached)."""
        if (index, n) not in self.compiled:
            t0 = time.perf_counter()
            chunk = make_chunk(
                self.phases[index].update,
                n,
                self.run.config.batch_size,
                len(self.run.seeds),
                self.run.sample,
                self.run.unroll_chunks,
            )
            self.compiled[(index, n)] = chunk.lower(self.carry, self.data).compile()
            self.progress.compile_time += time.perf_counter() - t0
        return self.compiled[(index, n)]

    def run_chunk(self, index: int, n: int) -> dict[str, np.ndarray]:
        """``n`` updates; the carry moves on only if every metric stayed finite."""
        compiled = self.compile(index, n)
        t0 = time.perf_counter()
        new_carry, metrics = compiled(self.carry, self.data)
        chunk = {k: np.asarray(v) for k, v in jax.device_get(metrics).items()}
        self.progress.train_time += time.perf_counter() - t0
        bad = first_bad(chunk)
        if bad is not None:
            at = self.progress.global_step + bad[0] + 1
            raise VacoError(
                f"{bad[1]} became NaN/inf at step {at} (phase {self.phases[index].name}); the last "
                f"good checkpoint is kept in {self.out.checkpoint}; lower the learning rate or "
                "check the data"
            )
        self.carry = new_carry
        self.progress.global_step += n
        return chunk

    def log(self, phase: Phase[Any], metrics: dict[str, np.ndarray]) -> None:
        """Chunk means of the losses, the health probes, and the collapse warning."""
        g, seeds, state = self.progress.global_step, self.run.seeds, self.carry.state
        health: list[dict[str, float]] = [{} for _ in seeds]
        for probe in (self.calibration, self.shares if phase.evaluates else None):
            rows = probe.metrics(state) if probe is not None else None
            for i, extra in enumerate(rows or []):
                health[i].update(extra)
        for i, seed in enumerate(seeds):
            row = {f"train/{k}": float(v[:, i].mean()) for k, v in metrics.items()}
            self.logger.log(g, seed, {**row, **health[i]}, phase.name)
        if "weight_ess" in metrics:
            ess = metrics["weight_ess"]
            for i, message in self.ess_watch.update(ess.mean(axis=0)):
                self.logger.warn(g, seeds[i], message)
                print(f"vaco: warning: seed {seeds[i]}: {message}", file=sys.stderr)
                if self.bar is not None:
                    self.bar.set_postfix(ess=f"{float(ess[:, i].mean()):.3f} LOW")

    def evaluate(self, final: bool = False) -> None:
        """Evaluate every seed now (a phase's last evaluation with the final episode count),
        log it and keep it in the progress."""
        n = self.run.final_eval_episodes if final else self.run.eval_episodes
        episodes = self.run.evaluate(self.carry.state, n)
        if episodes is None:
            return
        returns, success = episodes.returns, episodes.success
        g = self.progress.global_step
        self.progress.evals.append(episodes.record(g))
        for i, seed in enumerate(self.run.seeds):
            row = {
                "eval/return_mean": float(returns[i].mean()),
                "eval/return_std": float(returns[i].std()),
            }
            if success is not None:
                row["eval/success"] = float(success[i].mean())
            scores = self.run.scores(returns[i])
            if scores is not None:
                row["eval/score"] = float(scores.mean())
            self.logger.log(g, seed, row)
        scores = self.run.scores(returns)
        if self.bar is not None and scores is not None:
            self.bar.set_postfix(score=f"{float(scores.mean()):.1f}")

    def checkpoint(self, index: int, step: int) -> None:
        """Flush the metrics and save the carry with the progress (phase ``index`` at
        ``step``; a finished phase points at the next one)."""
        done = step == self.phases[index].steps
        self.progress.phase, self.progress.phase_step = (index + 1, 0) if done else (index, step)
        self.progress.metrics_offset = self.logger.flush()
        save_checkpoint(self.out.checkpoint, self.carry, self.progress.to_dict())

    def due(self, n: int) -> bool:
        every, g = self.run.run.eval_every, self.progress.global_step
        return every > 0 and g // every > (g - n) // every

    def run_all(self) -> tuple[Any, Progress]:
        """Every remaining chunk of every phase; returns the final state and progress."""
        try:
            for index, phase in enumerate(self.phases):
                if index < self.progress.phase:
                    continue
                step = self.progress.phase_step if index == self.progress.phase else 0
                while step < phase.steps:
                    n = min(self.run.run.chunk, phase.steps - step)
                    metrics = self.run_chunk(index, n)
                    step += n
                    self.log(phase, metrics)
                    if phase.evaluates and (self.due(n) or step == phase.steps):
                        self.evaluate(final=step == phase.steps)
                    self.checkpoint(index, step)
                    if self.bar is not None:
                        self.bar.set_description(phase.name)
                        self.bar.update(n)
        finally:
            self.logger.close()
            self.run.close_envs()
            if self.bar is not None:
                self.bar.close()
        return self.carry.state, self.progress


def train_loop(run: Run, out: RunDir, resume: bool, progress_bar: bool) -> tuple[Any, Progress]:
    """All seeds of ``run`` under vmap in this process; returns the final state and progress."""
    return Loop(run, out, resume, progress_bar).run_all()


def _differences(given: RunConfig, stored: RunConfig) -> list[str]:
    return [
        f"{f.name}={getattr(given, f.name)!r} (stored {getattr(stored, f.name)!r})"
        for f in dataclasses.fields(RunConfig)
        if getattr(given, f.name) != getattr(stored, f.name)
    ]


def _open_run(config: RunConfig | None, out: RunDir, resume: bool) -> Run:
    """The run to train into ``out``: the stored one on resume, else a new one."""
    if resume:
        if not out.config.exists():
            raise VacoError(
                f"{out.root}: no run to resume (config.yaml missing); start it with --out {out.root}"
            )
        stored = stored_config(out)
        diff = [] if config is None else _differences(config, stored)
        if diff:
            raise VacoError(
                f"--resume continues {out.root} as it was configured; {', '.join(diff)}; "
                "drop those settings or train into a new --out"
            )
        if not out.has_checkpoint():
            raise VacoError(
                f"{out.checkpoint}: no checkpoint yet (the run was stopped before its first); "
                f"delete {out.root} and start it again"
            )
        return stored_run(out)
    if config is None:
        raise VacoError("train needs a RunConfig unless it resumes")
    if out.checkpoint.exists() or out.result.exists():
        raise VacoError(
            f"{out.root}: already holds a run; use --resume {out.root} or choose another --out"
        )
    run = tune(Run(config))
    try:
        out.root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise io_error(out.root, exc) from exc
    run.write_files(out)
    return run


def train(
    config: RunConfig | None,
    out: str | os.PathLike[str],
    resume: bool = False,
    progress_bar: bool = True,
) -> RunResult:
    """Train ``config`` into directory ``out`` and return the result (also in result.json).

    With ``resume`` the stored run continues from its last checkpoint; ``config`` may then be
    None, and if given must equal the stored one.
    """
    run_dir = RunDir(Path(out))
    run = _open_run(config, run_dir, resume)
    # the code that trains is the code at the start: a long run outlives later commits
    made = stamp()
    start_wall = time.perf_counter()
    if resolve_parallel(run.run) == "processes":
        from vaco.loop.parallel import train_in_processes

        state, progress = train_in_processes(run, run_dir, resume, progress_bar)
    else:
        state, progress = train_loop(run, run_dir, resume, progress_bar)
    return finish(run, state, progress, run_dir, time.perf_counter() - start_wall, made)


def finish(
    run: Run, state: Any, progress: Progress, out: RunDir, wall: float, made: dict[str, str]
) -> RunResult:
    """Write result.json, the NumPy policies and the learning-curve plots; ``made`` is the
    commit and machine this training started on (`vaco.provenance.stamp`; for a resumed run,
    those of its last start)."""
    per_seed_rate = progress.global_step / max(progress.train_time, 1e-9)
    result = RunResult(
        algo=run.run.algo,
        dataset=run.dataset.info.name,
        env_id=run.env_id,
        seeds=run.seeds,
        domain=run.domain.name,
        steps_per_phase={p.name: p.steps for p in run.phases()},
        eval_episodes=run.eval_episodes,
        final_eval_episodes=run.final_eval_episodes,
        reference_scores=None if run.ref is None else list(run.ref),
        tuning=run.tuning or None,
        **summarize(run, progress.evals),
        wall_time_s=wall,
        train_time_s=progress.train_time,
        compile_time_s=progress.compile_time,
        updates=progress.global_step,
        updates_per_s_per_seed=per_seed_rate,
        updates_per_s_total=per_seed_rate * len(run.seeds),
        evaluated_with=simulator_versions(),
        commit=made["commit"],
        machine=made["machine"],
    )
    prep = run.prep
    # the NumPy policy file holds an MLP on state vectors; a pixel policy stays in the checkpoint
    for i, seed in enumerate([] if run.pixels else run.seeds):
        params = jax.tree_util.tree_map(lambda x, i=i: np.asarray(x[i]), state.policy.params)
        export_policy(
            out.policy(seed),
            params,
            np.asarray(prep.obs_mean),
            np.asarray(prep.obs_std),
            np.asarray(prep.action_low),
            np.asarray(prep.action_high),
            getattr(run.algo, "log_std_bounds", None),
        )
    write_json(out.result, result.to_dict())
    plot_run(out.root)
    return result

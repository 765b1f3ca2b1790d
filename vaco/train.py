"""The one training loop, for every algorithm.

`train(run, out)` loads the dataset, fits the preprocessing, initialises one state per seed
and runs the algorithm's phases in compiled chunks: ``run.chunk`` updates inside one
``lax.scan``, ``vmap``-ed over seeds. The host sees only chunk boundaries, where it checks
for NaN/inf, logs, evaluates and checkpoints. Algorithms never do any of that themselves.

A killed run resumes from its last checkpoint with `train(..., resume=True)` and ends with
the same parameters and scores as an uninterrupted run: the random keys travel in the
checkpoint and chunk boundaries fall at the same steps.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import yaml

from vaco.algos import ALGORITHMS, config_dict, make_config
from vaco.algos.base import Phase
from vaco.checkpoint import load_checkpoint, save_checkpoint
from vaco.data import (
    Batch,
    Preprocessing,
    check_env_compat,
    device_arrays,
    fit_preprocessing,
    load_dataset,
    normalized_score,
    reference_scores,
    sample_batch,
)
from vaco.diagnostics import Calibration, ESSWatch, TierShares
from vaco.errors import VacoError
from vaco.evaluate import env_sizes, evaluate
from vaco.export import export_policy
from vaco.logs import RunLogger, io_error

CHECKPOINT = "checkpoint.npz"


@dataclass(frozen=True)
class RunConfig:
    """One training run: an algorithm, a dataset and its seeds."""

    algo: str = "vaco"
    dataset: str = "projectile"
    seeds: tuple[int, ...] = (0, 1, 2)
    steps: int = 5000
    """Updates per phase (two-phase algorithms run a value phase first; see each config)."""
    chunk: int = 500
    """Updates per compiled call; logging, evaluation and checkpoints happen between chunks."""
    eval_every: int = 0
    """Evaluate every this many global steps in policy phases; 0: only at each phase's end."""
    eval_episodes: int = 10
    env: str | None = None
    """Evaluation environment; default: the dataset's metadata."""
    ref_min: float | None = None
    ref_max: float | None = None
    options: dict[str, Any] = field(default_factory=dict)
    """Overrides of the algorithm's config fields."""
    tensorboard: bool = True
    tensorboard_dir: str | None = None
    """Where TensorBoard event files go (default OUT/tb)."""
    parallel: str = "auto"
    """How seeds run side by side: auto, vmap (one program) or processes (one per core)."""

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["seeds"] = list(self.seeds)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise VacoError(f"unknown run settings {sorted(unknown)}; known: {sorted(known)}")
        values = dict(data)
        if "seeds" in values:
            values["seeds"] = tuple(int(s) for s in values["seeds"])
        return cls(**values)


def commit_id() -> str:
    """The source tree's git commit, with ``-dirty`` for uncommitted changes; else unknown."""
    root = Path(__file__).resolve().parent.parent
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return sha + ("-dirty" if dirty else "")


def machine_id() -> str:
    return f"{platform.machine()}-{os.cpu_count()}cpu-{jax.default_backend()}"


def make_chunk(update: Callable[..., Any], n: int, batch_size: int, n_seeds: int) -> Any:
    """``n`` updates of every seed in one compiled call; metrics come back as (n, seeds).

    Several seeds run under ``vmap``; a single seed runs without it, since XLA's CPU backend
    is slower on batched matmuls with a batch of one than on plain ones.
    """

    def one_seed(carry: dict[str, Any], data: Batch) -> tuple[dict[str, Any], dict[str, jax.Array]]:
        def body(c: dict[str, Any], _: None) -> tuple[dict[str, Any], dict[str, jax.Array]]:
            key, k_batch, k_update = jax.random.split(c["key"], 3)
            state, metrics = update(c["state"], sample_batch(data, k_batch, batch_size), k_update)
            return {"state": state, "key": key}, metrics

        return jax.lax.scan(body, carry, None, length=n)

    if n_seeds == 1:

        def single(
            carry: dict[str, Any], data: Batch
        ) -> tuple[dict[str, Any], dict[str, jax.Array]]:
            carry, metrics = one_seed(jax.tree_util.tree_map(lambda x: x[0], carry), data)
            expand = jax.tree_util.tree_map
            return expand(lambda x: x[None], carry), expand(lambda x: x[:, None], metrics)

        return jax.jit(single, donate_argnums=0)
    return jax.jit(jax.vmap(one_seed, in_axes=(0, None), out_axes=(0, 1)), donate_argnums=0)


def _first_bad(metrics: dict[str, np.ndarray]) -> tuple[int, str] | None:
    """(row, name) of the first non-finite metric in a chunk, if any."""
    first: tuple[int, str] | None = None
    for name, values in metrics.items():
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            row = int(np.argmax(bad))
            if first is None or row < first[0]:
                first = (row, name)
    return first


class Run:
    """Everything a run needs, resolved from its config (also used by `vaco eval`)."""

    def __init__(self, run: RunConfig) -> None:
        self.run = run
        self.dataset = load_dataset(run.dataset)
        self.env_id = run.env or self.dataset.info.env_id
        bounds = None
        if self.env_id:
            obs_dim, act_dim, low, high = env_sizes(self.env_id)
            check_env_compat(self.dataset, obs_dim, act_dim, self.env_id)
            bounds = (low, high)
        self.config = make_config(run.algo, run.options)
        self.prep: Preprocessing = fit_preprocessing(
            self.dataset, self.config.normalize_states, self.config.reward_mode, bounds
        )
        self.algo = ALGORITHMS[run.algo].cls(
            self.config, self.dataset.obs_dim, self.dataset.act_dim
        )
        override = None
        if (run.ref_min is None) != (run.ref_max is None):
            raise VacoError("give both --ref-min and --ref-max, or neither")
        if run.ref_min is not None and run.ref_max is not None:
            override = (run.ref_min, run.ref_max)
        self.ref = reference_scores(self.dataset.info, override)
        self.seeds = list(run.seeds)
        if not self.seeds:
            raise VacoError("no seeds given; pass e.g. --seeds 0,1,2")
        self._act = jax.jit(jax.vmap(self.algo.act))

    def initial_carry(self) -> dict[str, Any]:
        keys = jnp.stack([jax.random.PRNGKey(s) for s in self.seeds])
        split = jax.vmap(jax.random.split)(keys)
        return {"state": jax.vmap(self.algo.init)(split[:, 0]), "key": split[:, 1]}

    def phases(self) -> list[Phase]:
        return list(self.algo.phases(self.run.steps))

    def evaluate(
        self, state: Any, episodes: int, seeds: list[int] | None = None
    ) -> np.ndarray | None:
        """Returns per seed and episode, or None without an environment."""
        if not self.env_id:
            return None

        def policy(obs: np.ndarray) -> np.ndarray:
            unit = self._act(state, jnp.asarray(self.prep.normalize_obs(obs)))
            return self.prep.env_actions(np.asarray(unit))

        return evaluate(policy, self.env_id, seeds or self.seeds, episodes)

    def scores(self, returns: np.ndarray) -> np.ndarray | None:
        return None if self.ref is None else normalized_score(returns, self.ref)


def _eval_row(run: Run, returns: np.ndarray, i: int) -> dict[str, float]:
    row = {"eval/return_mean": float(returns[i].mean()), "eval/return_std": float(returns[i].std())}
    scores = run.scores(returns[i])
    if scores is not None:
        row["eval/score"] = float(scores.mean())
    return row


def write_json(path: Path, data: Any) -> None:
    """``data`` as JSON at ``path``, written to a temporary name first and renamed, so a
    killed writer leaves the old file or the new one, never half of one."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2, default=float) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise io_error(path, exc) from exc


def _prepare_dir(out: Path, run_cfg: RunConfig, resume: bool) -> RunConfig:
    config_path = out / "config.yaml"
    if resume:
        if not config_path.exists():
            raise VacoError(
                f"{out}: no run to resume (config.yaml missing); start it with --out {out}"
            )
        with config_path.open(encoding="utf-8") as f:
            stored = yaml.safe_load(f)
        return RunConfig.from_dict(stored["run"])
    if (out / CHECKPOINT).exists() or (out / "result.json").exists():
        raise VacoError(f"{out}: already holds a run; use --resume {out} or choose another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise io_error(out, exc) from exc
    return run_cfg


def resolve_parallel(run_cfg: RunConfig) -> str:
    """``vmap`` (all seeds in one program) or ``processes`` (one single-threaded process per
    core). ``auto`` takes processes on a multi-core CPU with several seeds, which
    benchmarks/throughput.py measured faster on this project's 2-core CPU, and vmap elsewhere
    (GPUs)."""
    if run_cfg.parallel not in ("auto", "vmap", "processes"):
        raise VacoError(f"unknown parallel mode '{run_cfg.parallel}'; use auto, vmap or processes")
    if run_cfg.parallel != "auto":
        return run_cfg.parallel
    cores = (
        len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    )
    if jax.default_backend() == "cpu" and cores >= 2 and len(run_cfg.seeds) >= 2:
        return "processes"
    return "vmap"


def _write_run_files(out: Path, run: Run) -> None:
    tmp = out / ".config.yaml.tmp"
    try:
        tmp.write_text(
            yaml.safe_dump(
                {"run": run.run.to_dict(), "algorithm": config_dict(run.config)}, sort_keys=False
            ),
            encoding="utf-8",
        )
        os.replace(tmp, out / "config.yaml")
    except OSError as exc:
        raise io_error(out / "config.yaml", exc) from exc
    write_json(
        out / "dataset.json",
        {
            "dataset": run.dataset.summary(),
            "preprocessing": run.prep.to_dict(),
            "env_id": run.env_id,
            "reference_scores": run.ref,
        },
    )


def train(
    run_cfg: RunConfig, out: str | os.PathLike[str], resume: bool = False, progress_bar: bool = True
) -> dict[str, Any]:
    """Train ``run_cfg`` into directory ``out`` and return the result (also in result.json)."""
    out = Path(out)
    run_cfg = _prepare_dir(out, run_cfg, resume)
    run = Run(run_cfg)
    if not resume:
        _write_run_files(out, run)
    start_wall = time.perf_counter()
    if resolve_parallel(run_cfg) == "processes":
        from vaco.parallel import train_in_processes

        state, progress = train_in_processes(run, out, resume, progress_bar)
    else:
        state, progress = train_loop(run, out, resume, progress_bar)
    return finish(run, state, progress, out, time.perf_counter() - start_wall)


def train_loop(run: Run, out: Path, resume: bool, progress_bar: bool) -> tuple[Any, dict[str, Any]]:
    """All seeds of ``run`` under vmap in this process; returns the final state and progress."""
    run_cfg = run.run
    carry = run.initial_carry()
    progress: dict[str, Any] = {
        "phase": 0,
        "phase_step": 0,
        "global_step": 0,
        "metrics_offset": 0,
        "evals": [],
        "train_time": 0.0,
        "compile_time": 0.0,
    }
    if resume:
        carry, progress = load_checkpoint(out / CHECKPOINT, carry)
    logger = RunLogger(
        out,
        run.seeds,
        offset=progress["metrics_offset"] if resume else None,
        tensorboard_dir=(Path(run_cfg.tensorboard_dir) if run_cfg.tensorboard_dir else out / "tb")
        if run_cfg.tensorboard
        else None,
    )
    phases = run.phases()
    total = sum(p.steps for p in phases)
    processed = run.prep.apply(run.dataset)
    data = device_arrays(processed)
    calibration = (
        Calibration(run.algo, processed, run.config.discount)
        if hasattr(run.algo, "q_values")
        else None
    )
    shares = (
        TierShares(run.algo, data, run.dataset, run.config.batch_size)
        if hasattr(run.algo, "weights_for")
        else None
    )
    ess_watch = ESSWatch(len(run.seeds))
    bar = None
    if progress_bar:
        from tqdm import tqdm

        bar = tqdm(
            total=total,
            initial=progress["global_step"],
            unit="upd",
            dynamic_ncols=True,
            file=sys.stderr,
        )
    compiled: dict[tuple[int, int], Any] = {}
    try:
        for index, phase in enumerate(phases):
            if index < progress["phase"]:
                continue
            step = progress["phase_step"] if index == progress["phase"] else 0
            while step < phase.steps:
                n = min(run_cfg.chunk, phase.steps - step)
                if (index, n) not in compiled:
                    t0 = time.perf_counter()
                    compiled[(index, n)] = (
                        make_chunk(phase.update, n, run.config.batch_size, len(run.seeds))
                        .lower(carry, data)
                        .compile()
                    )
                    progress["compile_time"] += time.perf_counter() - t0
                t0 = time.perf_counter()
                new_carry, metrics = compiled[(index, n)](carry, data)
                metrics = {k: np.asarray(v) for k, v in jax.device_get(metrics).items()}
                progress["train_time"] += time.perf_counter() - t0
                bad = _first_bad(metrics)
                if bad is not None:
                    at = progress["global_step"] + bad[0] + 1
                    raise VacoError(
                        f"{bad[1]} became NaN/inf at step {at} (phase {phase.name}); the last good "
                        f"checkpoint is kept in {out / CHECKPOINT}; lower the learning rate or check the data"
                    )
                carry = new_carry
                step += n
                progress["global_step"] += n
                g = progress["global_step"]
                health: list[dict[str, float]] = [{} for _ in run.seeds]
                for probe in (calibration, shares if phase.name != "value" else None):
                    rows = probe.metrics(carry["state"]) if probe is not None else None
                    for i, extra in enumerate(rows or []):
                        health[i].update(extra)
                for i, seed in enumerate(run.seeds):
                    row = {f"train/{k}": float(v[:, i].mean()) for k, v in metrics.items()}
                    logger.log(g, seed, {**row, **health[i]}, phase.name)
                if "weight_ess" in metrics:
                    for i, message in ess_watch.update(metrics["weight_ess"].mean(axis=0)):
                        logger.warn(g, run.seeds[i], message)
                        print(f"vaco: warning: seed {run.seeds[i]}: {message}", file=sys.stderr)
                        if bar is not None:
                            bar.set_postfix(
                                ess=f"{float(metrics['weight_ess'][:, i].mean()):.3f} LOW"
                            )
                crossed = run_cfg.eval_every > 0 and (g // run_cfg.eval_every) > (
                    (g - n) // run_cfg.eval_every
                )
                if phase.name != "value" and (crossed or step == phase.steps):
                    returns = run.evaluate(carry["state"], run_cfg.eval_episodes)
                    if returns is not None:
                        record = {"step": g, "returns": returns.tolist()}
                        progress["evals"].append(record)
                        for i, seed in enumerate(run.seeds):
                            logger.log(g, seed, _eval_row(run, returns, i))
                        scores = run.scores(returns)
                        if bar is not None and scores is not None:
                            bar.set_postfix(score=f"{float(scores.mean()):.1f}")
                progress["phase"], progress["phase_step"] = index, step
                if step == phase.steps:
                    progress["phase"], progress["phase_step"] = index + 1, 0
                progress["metrics_offset"] = logger.flush()
                save_checkpoint(out / CHECKPOINT, carry, progress)
                if bar is not None:
                    bar.set_description(phase.name)
                    bar.update(n)
    finally:
        logger.close()
        if bar is not None:
            bar.close()
    return carry["state"], progress


def summarize(run: Run, evals: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-seed final and best evaluation, and mean +- std (over seeds, ddof 0) of the final."""
    per_seed: dict[str, Any] = {}
    summary: dict[str, Any] = {"per_seed": per_seed}
    if not evals:
        return summary
    final = np.asarray(evals[-1]["returns"])
    history = [np.asarray(e["returns"]).mean(axis=1) for e in evals]
    for i, seed in enumerate(run.seeds):
        seed_hist = [h[i] for h in history]
        best = int(np.argmax(seed_hist))
        entry: dict[str, Any] = {
            "final": {"step": evals[-1]["step"], "return": float(final[i].mean())},
            "best": {"step": evals[best]["step"], "return": float(seed_hist[best])},
        }
        if run.ref is not None:
            entry["final"]["score"] = float(normalized_score(final[i].mean(), run.ref))
            entry["best"]["score"] = float(normalized_score(seed_hist[best], run.ref))
        per_seed[str(seed)] = entry
    final_means = final.mean(axis=1)
    summary["return_mean"], summary["return_std"] = (
        float(final_means.mean()),
        float(final_means.std()),
    )
    if run.ref is not None:
        scores = normalized_score(final_means, run.ref)
        summary["score_mean"], summary["score_std"] = float(scores.mean()), float(scores.std())
    return summary


def finish(
    run: Run, state: Any, progress: dict[str, Any], out: Path, wall: float
) -> dict[str, Any]:
    """Write result.json, the NumPy policies and the learning-curve plots."""
    result: dict[str, Any] = {
        "algo": run.run.algo,
        "dataset": run.dataset.info.name,
        "env_id": run.env_id,
        "seeds": run.seeds,
        "steps_per_phase": {p.name: p.steps for p in run.phases()},
        "reference_scores": run.ref,
        **summarize(run, progress["evals"]),
        "wall_time_s": wall,
        "train_time_s": progress["train_time"],
        "compile_time_s": progress["compile_time"],
        "updates": progress["global_step"],
        "updates_per_s_per_seed": progress["global_step"] / max(progress["train_time"], 1e-9),
        "commit": commit_id(),
        "machine": machine_id(),
    }
    result["updates_per_s_total"] = result["updates_per_s_per_seed"] * len(run.seeds)
    for i, seed in enumerate(run.seeds):
        params = jax.tree_util.tree_map(lambda x, i=i: np.asarray(x[i]), state["policy"].params)
        try:
            export_policy(
                out / f"policy_seed{seed}.npz",
                params,
                np.asarray(run.prep.obs_mean),
                np.asarray(run.prep.obs_std),
                np.asarray(run.prep.action_low),
                np.asarray(run.prep.action_high),
            )
        except OSError as exc:
            raise io_error(out / f"policy_seed{seed}.npz", exc) from exc
    write_json(out / "result.json", result)
    from vaco.analysis.plots import plot_run

    plot_run(out)
    return result

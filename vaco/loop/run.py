"""A run: its config, its directory, its progress, and everything resolved from them.

- `RunConfig`: what the user asks for (algorithm, dataset, seeds, budget), checked when built.
- `RunDir`: the run directory's file names, in one place.
- `Run`: the config resolved: the dataset, the algorithm, the preprocessing (fitted on a new
  run, restored from ``dataset.json`` on a stored one) and the evaluation environment.
- `Progress`: where a run stands; it travels in every checkpoint.
- `load_run(dir)`: a stored run with its preprocessing, state and progress, as `vaco eval`,
  the weight studies and ``--resume`` need it. `evaluate_run` re-evaluates one.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import yaml

from vaco.algos import ALGORITHMS, field_names, make_config
from vaco.algos.base import Algorithm, Phase
from vaco.algos.configs import CommonConfig
from vaco.algos.pixels import PixelAlgorithm
from vaco.checkpoint import load_checkpoint
from vaco.config import RunConfig
from vaco.data import (
    Batch,
    Dataset,
    DatasetInfo,
    Preprocessing,
    check_env_compat,
    fit_preprocessing,
    normalized_score,
    reference_scores,
    sample_batch,
)
from vaco.data.domains import Domain, domain_of
from vaco.data.pixels import PixelDataset
from vaco.data.sampling import Sampler, sampler_for
from vaco.data.sources import load_any
from vaco.envs.make import EvalEnv, env_sizes
from vaco.errors import VacoError
from vaco.evaluate import EnvPool, Episodes, EvalRecord, evaluate
from vaco.io import write_json, write_text
from vaco.provenance import usable_cores
from vaco.results import Point, RunResult, SeedResult

RUN_FILES = {
    "config": "config.yaml",
    "dataset": "dataset.json",
    "checkpoint": "checkpoint.npz",
    "metrics": "metrics.jsonl",
    "result": "result.json",
    "curves": "curves.png",
    "tensorboard": "tb",
    "worker_spec": "worker.yaml",
    "done": "done",
}
"""The files of a run directory. ``worker_spec`` and ``done`` exist only in the worker
directories of processes mode (`vaco.loop.parallel`): a worker's run config and preprocessing,
and its mark that its loop finished."""


def domain_defaults(domain: Domain, algo: str) -> dict[str, Any]:
    """The settings ``domain`` gives algorithm ``algo``: its `Domain.algo_defaults`, then
    those of the family in `Domain.family_defaults` that shares ``algo``'s config class."""
    defaults = dict(domain.algo_defaults)
    if algo in ALGORITHMS:
        own = ALGORITHMS[algo].config_cls
        for family, options in domain.family_defaults.items():
            if ALGORITHMS[family].config_cls is own:
                defaults |= options
    return defaults


@dataclass(frozen=True)
class RunDir:
    """A run directory's files by name (`RUN_FILES`)."""

    root: Path
    config: Path = field(init=False)
    dataset: Path = field(init=False)
    checkpoint: Path = field(init=False)
    metrics: Path = field(init=False)
    result: Path = field(init=False)
    curves: Path = field(init=False)
    tensorboard: Path = field(init=False)
    worker_spec: Path = field(init=False)
    done: Path = field(init=False)

    def __post_init__(self) -> None:
        for name, file in RUN_FILES.items():
            object.__setattr__(self, name, self.root / file)

    def has_checkpoint(self) -> bool:
        """A checkpoint of its own, or of a worker in processes mode (a run to resume)."""
        return self.checkpoint.exists() or any(self.root.glob("workers/g*/checkpoint.npz"))

    def policy(self, seed: int) -> Path:
        return self.root / f"policy_seed{seed}.npz"

    def worker(self, index: int) -> RunDir:
        """The directory of worker ``index`` in processes mode."""
        return RunDir(self.root / "workers" / f"g{index}")


@dataclass
class Progress:
    """Where a run stands at a checkpoint."""

    phase: int = 0
    """Index of the phase being run."""
    phase_step: int = 0
    """Updates done in that phase."""
    global_step: int = 0
    """Updates done in all phases."""
    metrics_offset: int = 0
    """Byte length of metrics.jsonl at the checkpoint (a resumed run truncates to it)."""
    evals: list[EvalRecord] = field(default_factory=list)
    """Every evaluation so far."""
    train_time: float = 0.0
    compile_time: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "evals": [e.to_dict() for e in self.evals]}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Progress:
        evals = [EvalRecord.from_dict(e) for e in data.get("evals", [])]
        return cls(**{**data, "evals": evals})


class Carry(NamedTuple):
    """What the compiled loop carries per seed: the algorithm's state and the random key."""

    state: Any
    key: jax.Array


def eval_env_for(
    config: RunConfig, info: DatasetInfo, domain: Domain, keys: list[str] | None
) -> EvalEnv | None:
    """The evaluation env: ``--env`` or the dataset's stored spec (a Minari eval spec keeps
    its keyword arguments), made D4RL's by the domain's keyword arguments and step limit,
    flattening dict observations in the order ``keys``."""
    stored = info.extra.get("eval_env") or {}
    env_id = config.env or stored.get("id") or info.env_id
    if not env_id:
        return None
    same = stored.get("id") == env_id
    kwargs = {**(stored.get("kwargs") or {} if same else {}), **domain.eval_env_kwargs}
    steps = domain.eval_max_steps or (stored.get("max_episode_steps") if same else None)
    return EvalEnv(env_id, kwargs, steps, None if keys is None else tuple(keys), domain.success)


def _reference(config: RunConfig, info: DatasetInfo, domain: Domain) -> tuple[Any, str]:
    """Reference scores and where they came from. A domain that changes the evaluation env
    (AntMaze, Kitchen) is scored against D4RL's table, since the dataset's own references
    were measured in the env as recorded."""
    if config.ref_min is not None and config.ref_max is not None:
        return (config.ref_min, config.ref_max), "--ref-min/--ref-max"
    stored = (info.extra.get("eval_env") or {}).get("kwargs") or {}
    changed = any(stored.get(k) != v for k, v in domain.eval_env_kwargs.items())
    if info.ref_min_score is not None and info.ref_max_score is not None and not changed:
        return reference_scores(info), "dataset metadata"
    table = dataclasses.replace(info, ref_min_score=None, ref_max_score=None)
    ref = reference_scores(table)
    return ref, "d4rl table" if ref is not None else "none"


class Run:
    """A `RunConfig` resolved. ``prep`` restores stored preprocessing instead of fitting it;
    ``domain_options`` restores the domain defaults a stored run applied, so that a run
    resumes with the settings it started with even if the domain table changed since."""

    def __init__(
        self,
        config: RunConfig,
        prep: Preprocessing | None = None,
        domain_options: dict[str, Any] | None = None,
    ) -> None:
        self.run = config
        self.dataset: Dataset | PixelDataset = load_any(config.dataset, env=config.env)
        self.sample: Sampler = sampler_for(self.dataset)
        """The compiled loop's minibatch sampler for this dataset's layout."""
        info = self.dataset.info
        self.domain = domain_of(config.env, info.env_id, info.name)
        # the order the observations were flattened in: the stored run's, else the reader's
        keys = info.extra.get("obs_keys") if prep is None else prep.obs_keys
        self.eval_env = eval_env_for(config, info, self.domain, keys)
        self.env_id = None if self.eval_env is None else self.eval_env.id
        self.eval_episodes = config.eval_episodes or self.domain.eval_episodes
        self.final_eval_episodes = config.final_eval_episodes or self.eval_episodes
        bounds = None
        if self.eval_env is not None:
            obs_dim, act_dim, low, high = env_sizes(self.eval_env)
            check_env_compat(self.dataset, obs_dim, act_dim, self.eval_env.id)
            bounds = (low, high)
        fields = field_names(config.algo) if config.algo in ALGORITHMS else set()
        preset = ALGORITHMS[config.algo].preset if config.algo in ALGORITHMS else {}
        defaults = (
            domain_defaults(self.domain, config.algo) if domain_options is None else domain_options
        )
        self.domain_options = {  # the run's own options and a named variant's preset win
            k: v
            for k, v in defaults.items()
            if k in fields and k not in config.options and k not in preset
        }
        self.config: CommonConfig = make_config(
            config.algo, {**self.domain_options, **config.options}
        )
        if prep is None:
            prep = fit_preprocessing(
                self.dataset, self.config.normalize_states, self.config.reward_mode, bounds
            )
        elif len(prep.obs_mean) != self.dataset.obs_dim and prep.obs_mean:
            raise VacoError(
                f"{config.dataset}: the stored preprocessing is for {len(prep.obs_mean)}-dimensional "
                f"observations, the dataset has {self.dataset.obs_dim}; train a new run on it"
            )
        self.prep = prep
        self.algo: Algorithm[Any] = self.build_algorithm(self.config)
        self.ref, self.ref_source = _reference(config, info, self.domain)
        self.seeds = list(config.seeds)
        self._act = jax.jit(jax.vmap(self.algo.act))
        self.envs = EnvPool()
        """The evaluation environments, made once and reused (`close_envs` closes them)."""
        self.tuning: dict[str, Any] = {}
        """Settings chosen by measurement when the run started (`vaco.loop.tuning`)."""

    def hold_frames_once(self, frames: Any) -> None:
        """Point a pixel dataset at ``frames``, its device copy, so the host copy can go: on a
        CPU the device's memory is the host's, and the frames would be held twice."""
        if isinstance(self.dataset, PixelDataset):
            self.dataset = self.dataset.replace(frames=frames)

    @property
    def pixels(self) -> bool:
        """Whether the observations are frame stacks (the algorithm reads them through DrQ's
        encoder)."""
        return isinstance(self.dataset, PixelDataset)

    @property
    def unroll_chunks(self) -> bool:
        """Whether a chunk's updates are written out rather than looped over: on pixels on a
        CPU, where XLA ran DrQ's encoder gradient 7 times slower inside a loop (7.0 against
        0.93-0.98 s for a batch of 32, measured with a scan of 4 updates rolled and
        unrolled); keep such chunks short, since each update is compiled."""
        return self.pixels and jax.default_backend() == "cpu"

    def build_algorithm(self, config: CommonConfig) -> Any:
        """The run's algorithm with ``config``, sized for its dataset; on pixels, wrapped
        behind DrQ's encoder (`vaco.algos.pixels`)."""
        cls = ALGORITHMS[self.run.algo].cls
        if isinstance(self.dataset, PixelDataset):  # (not self.pixels: mypy narrows on this)
            return PixelAlgorithm(cls, config, self.dataset.obs_shape, self.dataset.act_dim)
        return cls(config, self.dataset.obs_dim, self.dataset.act_dim)

    def with_options(self, changes: dict[str, Any]) -> Run:
        """This run with algorithm options changed, in place (the data are not reloaded):
        the stored run config carries them, so a resumed run and its workers see them."""
        self.run = dataclasses.replace(self.run, options={**self.run.options, **changes})
        self.config = make_config(self.run.algo, {**self.domain_options, **self.run.options})
        self.algo = self.build_algorithm(self.config)
        self._act = jax.jit(jax.vmap(self.algo.act))
        return self

    def initial_carry(self) -> Carry:
        """Each seed's initial state, made by one compiled program: run op by op, a
        network's initialisation compiled each of its few dozen operations apart (17 of
        BC's 41 s on the projectile toy, the others being its 2000 updates and evaluation)."""
        keys = jnp.stack([jax.random.PRNGKey(s) for s in self.seeds])
        split = jax.vmap(jax.random.split)(keys)
        return Carry(jax.jit(jax.vmap(self.algo.init))(split[:, 0]), split[:, 1])

    def phases(self) -> list[Phase[Any]]:
        return list(self.algo.phases(self.run.steps))

    def evaluate(
        self, state: Any, episodes: int, seeds: list[int] | None = None
    ) -> Episodes | None:
        """Returns (and success) per seed and episode, or None without an environment."""
        if self.eval_env is None:
            return None

        def policy(obs: np.ndarray) -> np.ndarray:
            unit = self._act(state, jnp.asarray(self.prep.normalize_obs(obs)))
            return self.prep.env_actions(np.asarray(unit))

        return evaluate(policy, self.eval_env, seeds or self.seeds, episodes, pool=self.envs)

    def close_envs(self) -> None:
        """Close the environments this run's evaluations keep open."""
        self.envs.close()

    def scores(self, returns: np.ndarray) -> np.ndarray | None:
        return None if self.ref is None else normalized_score(returns, self.ref)

    def write_files(self, out: RunDir) -> None:
        """config.yaml (the run and the algorithm's resolved config) and dataset.json (the
        dataset's summary and the preprocessing that evaluation reuses)."""
        config = {
            "run": self.run.to_dict(),
            "algorithm": dataclasses.asdict(self.config),
            "domain": {
                "name": self.domain.name,
                "eval_episodes": self.eval_episodes,
                "algorithm_defaults_applied": self.domain_options,
                "conventions": _plain(self.domain.to_dict()),
            },
        }
        if self.tuning:
            config["tuning"] = self.tuning
        write_text(out.config, yaml.safe_dump(config, sort_keys=False))
        write_json(
            out.dataset,
            {
                "dataset": self.dataset.summary(),
                "preprocessing": self.prep.to_dict(),
                "env_id": self.env_id,
                "eval_env": None if self.eval_env is None else self.eval_env.to_dict(),
                "observation_keys": self.prep.obs_keys,
                "reference_scores": self.ref,
                "reference_source": self.ref_source,
            },
        )


def _plain(value: Any) -> Any:
    """Tuples as lists, so that ``yaml.safe_dump`` writes plain YAML."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _read_config(out: RunDir) -> tuple[RunConfig, dict[str, Any]]:
    """The stored run config of ``out`` and the whole config.yaml it came from."""
    if not out.config.exists():
        raise VacoError(f"{out.root}: not a vaco run directory (config.yaml missing)")
    try:
        stored = yaml.safe_load(out.config.read_text(encoding="utf-8"))
        return RunConfig.from_dict(stored["run"]), stored
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        raise VacoError(f"{out.config}: unreadable run config; it was not written by vaco") from exc


def stored_config(out: RunDir) -> RunConfig:
    return _read_config(out)[0]


def _applied_domain_defaults(stored: dict[str, Any]) -> dict[str, Any] | None:
    """The domain defaults a stored run applied (None for runs from before they were kept)."""
    domain = stored.get("domain")
    applied = domain.get("algorithm_defaults_applied") if isinstance(domain, dict) else None
    return dict(applied) if isinstance(applied, dict) else None


def stored_run(out: RunDir) -> Run:
    """The stored run of ``out``, resolved as it was when it started: its config, its
    preprocessing and the domain defaults it applied, from one read of config.yaml."""
    config, stored = _read_config(out)
    return Run(config, stored_preprocessing(out), _applied_domain_defaults(stored))


def stored_preprocessing(out: RunDir) -> Preprocessing:
    try:
        data = json.loads(out.dataset.read_text(encoding="utf-8"))
        return Preprocessing.from_dict(data["preprocessing"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise VacoError(
            f"{out.dataset}: missing or unreadable; the run directory is incomplete"
        ) from exc


class StoredRun(NamedTuple):
    run: Run
    carry: Carry
    progress: Progress
    dir: RunDir


def load_run(out: str | Path) -> StoredRun:
    """A stored run, with the preprocessing it trained with and its last checkpoint."""
    run_dir = RunDir(Path(out))
    run = stored_run(run_dir)
    if not run_dir.checkpoint.exists():
        raise VacoError(
            f"{run_dir.checkpoint}: no checkpoint, so no trained state to load (a grid's "
            "committed cells keep none); train the run again to make one"
        )
    # the checkpoint gives every value: the template needs only the carry's shapes and dtypes
    carry, progress = load_checkpoint(run_dir.checkpoint, jax.eval_shape(run.initial_carry))
    return StoredRun(run, carry, Progress.from_dict(progress), run_dir)


LAST_EVALS = 3
"""A run's last-evaluations score averages this many evaluations (each seed's own)."""


def summarize(run: Run, evals: list[EvalRecord], seeds: list[int] | None = None) -> dict[str, Any]:
    """`RunResult`'s evaluation fields: per seed the final, best and last-three-mean
    evaluation, and mean +- std (over seeds, ddof 0) of the final and of the last-three mean."""
    seeds = run.seeds if seeds is None else seeds
    if not evals:
        return {}
    final = np.asarray(evals[-1].returns)
    success = None if evals[-1].success is None else np.asarray(evals[-1].success)
    history = [np.asarray(e.returns).mean(axis=1) for e in evals]

    def score(value: Any) -> float | None:
        return None if run.ref is None else float(np.mean(normalized_score(value, run.ref)))

    per_seed: dict[int, SeedResult] = {}
    for i, seed in enumerate(seeds):
        seed_hist = [h[i] for h in history]
        best = int(np.argmax(seed_hist))
        last = np.asarray(seed_hist[-LAST_EVALS:])
        per_seed[seed] = SeedResult(
            final=Point(
                float(final[i].mean()),
                score(final[i].mean()),
                step=evals[-1].step,
                success=None if success is None else float(success[i].mean()),
            ),
            best=Point(float(seed_hist[best]), score(seed_hist[best]), step=evals[best].step),
            last3=Point(float(last.mean()), score(last), evaluations=len(last)),
        )
    final_means = final.mean(axis=1)
    summary: dict[str, Any] = {
        "per_seed": per_seed,
        "return_mean": float(final_means.mean()),
        "return_std": float(final_means.std()),
    }
    if run.ref is not None:
        scores = normalized_score(final_means, run.ref)
        last3 = np.asarray([per_seed[seed].last3.score for seed in seeds])  # type: ignore[union-attr]
        summary.update(
            score_mean=float(scores.mean()),
            score_std=float(scores.std()),
            last3_score_mean=float(last3.mean()),
            last3_score_std=float(last3.std()),
        )
    if success is not None:
        rates = success.mean(axis=1)
        summary.update(
            success_metric=run.domain.success,
            success_mean=float(rates.mean()),
            success_std=float(rates.std()),
        )
    return summary


def evaluate_run(
    out: str | Path, episodes: int | None = None, seed: int | None = None
) -> RunResult:
    """Re-evaluate a stored run (all seeds, or one) with its stored preprocessing."""
    stored = load_run(out)
    run, state, seeds = stored.run, stored.carry.state, stored.run.seeds
    if seed is not None:
        if seed not in seeds:
            raise VacoError(f"seed {seed} is not in this run (seeds {seeds})")
        i = seeds.index(seed)
        state = jax.tree_util.tree_map(lambda x: x[i : i + 1], state)
        seeds = [seed]
    if episodes is not None and episodes < 1:
        raise VacoError(f"episodes must be at least 1 (got {episodes})")
    try:
        evaluated = run.evaluate(state, episodes or run.eval_episodes, seeds)
    finally:
        run.close_envs()
    if evaluated is None:
        raise VacoError("no evaluation environment; pass --env when training")
    record = evaluated.record(-1)
    return RunResult(
        algo=run.run.algo,
        dataset=run.dataset.info.name,
        env_id=run.env_id,
        seeds=seeds,
        **summarize(run, [record], seeds),
        episode_returns=dict(zip(map(str, seeds), record.returns, strict=True)),
        episode_lengths=dict(zip(map(str, seeds), evaluated.lengths.tolist(), strict=True)),
    )


def make_chunk(
    update: Callable[..., Any],
    n: int,
    batch_size: int,
    n_seeds: int,
    sample: Sampler = sample_batch,
    unroll: bool = False,
) -> Any:
    """``n`` updates of every seed in one compiled call; metrics come back as (n, seeds).
    ``sample`` draws each minibatch from the device data (`vaco.data.sampling.sampler_for`).

    Several seeds run under ``vmap``; a single seed runs without it, since XLA's CPU backend
    is slower on batched matmuls with a batch of one than on plain ones. ``unroll`` writes
    the ``n`` updates out instead of looping over them: XLA's CPU backend runs convolutions
    inside a loop about 7 times slower than outside one (`Run.unroll_chunks`).
    """

    def one_seed(carry: Carry, data: Batch) -> tuple[Carry, dict[str, jax.Array]]:
        def body(c: Carry, _: None) -> tuple[Carry, dict[str, jax.Array]]:
            key, k_batch, k_update = jax.random.split(c.key, 3)
            state, metrics = update(c.state, sample(data, k_batch, batch_size), k_update)
            return Carry(state, key), metrics

        return jax.lax.scan(body, carry, None, length=n, unroll=unroll)

    if n_seeds == 1:

        def single(carry: Carry, data: Batch) -> tuple[Carry, dict[str, jax.Array]]:
            carry, metrics = one_seed(jax.tree_util.tree_map(lambda x: x[0], carry), data)
            expand = jax.tree_util.tree_map
            return expand(lambda x: x[None], carry), expand(lambda x: x[:, None], metrics)

        return jax.jit(single, donate_argnums=0)
    return jax.jit(jax.vmap(one_seed, in_axes=(0, None), out_axes=(0, 1)), donate_argnums=0)


def resolve_parallel(config: RunConfig) -> str:
    """``vmap`` (all seeds in one program) or ``processes`` (single-threaded processes).
    ``auto`` takes processes on a multi-core CPU with several seeds, which
    benchmarks/throughput.py measured faster on this project's 2-core CPU, and vmap elsewhere
    (GPUs)."""
    if config.parallel != "auto":
        return config.parallel
    if jax.default_backend() == "cpu" and len(usable_cores()) >= 2 and len(config.seeds) >= 2:
        return "processes"
    return "vmap"

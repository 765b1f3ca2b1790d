"""Several runs as one job: a sweep over algorithms x datasets x seeds x overrides, and
`compare`, several algorithms side by side on one dataset.

A sweep config (YAML, see configs/) names the grid::

    name: table1-v5-cpu
    datasets: [datasets/Hopper-v5-medium-replay.hdf5, {spec: hopper_medium-v2.hdf5, env: Hopper-v5}]
    algos: [bc, iql, {label: vaco-r5, algo: vaco, options: {weight_ratio: 5}}]
    seeds: [0, 1, 2]
    run: {steps: 20000, eval_every: 5000, eval_episodes: 10}   # any RunConfig field
    options: {hidden: 256}            # for every algorithm that has the field
    overrides: {lr-low: {lr: 1e-4}}   # optional: crossed with every algorithm

Every cell is one seed of one algorithm on one dataset, trained into its own run directory
``OUT/DATASET/LABEL/seedN`` by `run_cell`: one single-threaded process per cell, several
side by side (one per core by default), or Ray tasks (`run_on_ray`) on a cluster. A finished
cell (its result.json) is skipped; a cell whose process died resumes from its own
checkpoint, so a resumed cell's numbers equal an uninterrupted one's; a cell another
sweep's worker is running (`live_worker`) is left to it. `vaco report OUT`
turns the directory into tables and figures. With ``hours``, a local sweep starts only the
cells expected to finish in that time (`expected_seconds`), so a machine that goes away at a
known time (a batch job's time limit) loses no half-trained cell; the rest are left for the
next start.
"""

from __future__ import annotations

import dataclasses
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from vaco.algos import field_names, make_config
from vaco.errors import VacoError
from vaco.io import read_config, write_text
from vaco.loop.run import RunConfig, RunDir
from vaco.provenance import usable_cores
from vaco.results import RunResult

CELL_FILE = "cell.yaml"
"""A cell's description in its run directory: the sweep, label, dataset, seed and config."""
WORKER_PID = "worker.pid"
"""The pid of the worker a local sweep started on the cell (`live_worker` reads it)."""
SWEEP_FILE = "sweep.yaml"
"""The sweep's config, copied into its output directory."""


@dataclass(frozen=True)
class AlgoEntry:
    label: str
    algo: str
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class DatasetEntry:
    spec: str
    env: str | None = None
    """The evaluation environment, where the dataset's metadata names none (D4RL's files)."""


@dataclass(frozen=True)
class Cell:
    dataset: str
    label: str
    algo: str
    options: dict[str, Any]
    seed: int
    env: str | None = None

    @property
    def dataset_name(self) -> str:
        return dataset_name(self.dataset)

    @property
    def key(self) -> str:
        return f"{self.dataset_name}/{self.label}/seed{self.seed}"


def dataset_name(spec: str) -> str:
    """A dataset's short name: a file's stem, else the spec with ``/`` as ``_``."""
    return Path(spec).stem if spec.endswith((".hdf5", ".h5")) else spec.replace("/", "_")


@dataclass(frozen=True)
class SweepConfig:
    name: str
    datasets: tuple[DatasetEntry, ...]
    algos: tuple[AlgoEntry, ...]
    seeds: tuple[int, ...]
    run: dict[str, Any] = field(default_factory=dict)
    """RunConfig fields shared by every cell."""
    options: dict[str, Any] = field(default_factory=dict)
    """Algorithm fields for every algorithm that has them."""
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Named option sets, each crossed with every algorithm."""
    out: str | None = None

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "sweep config") -> SweepConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise VacoError(f"{source}: unknown keys {sorted(unknown)}; known: {sorted(known)}")
        for key in ("name", "datasets", "algos", "seeds"):
            if not data.get(key):
                raise VacoError(f"{source}: '{key}' is missing or empty")
        algos = []
        for entry in data["algos"]:
            if isinstance(entry, str):
                algos.append(AlgoEntry(entry, entry))
            elif isinstance(entry, dict) and "algo" in entry:
                label = str(entry.get("label", entry["algo"]))
                algos.append(AlgoEntry(label, str(entry["algo"]), dict(entry.get("options") or {})))
            else:
                raise VacoError(f"{source}: an algos entry is a name or {{label, algo, options}}")
        datasets = []
        for entry in data["datasets"]:
            if isinstance(entry, str):
                datasets.append(DatasetEntry(entry))
            elif isinstance(entry, dict) and "spec" in entry:
                datasets.append(DatasetEntry(str(entry["spec"]), entry.get("env")))
            else:
                raise VacoError(f"{source}: a datasets entry is a spec or {{spec, env}}")
        run = dict(data.get("run") or {})
        for key in ("algo", "dataset", "seeds", "options"):
            if key in run:
                raise VacoError(f"{source}: run.{key} is set by the grid; use the top-level keys")
        config = cls(
            name=str(data["name"]),
            datasets=tuple(datasets),
            algos=tuple(algos),
            seeds=tuple(int(s) for s in data["seeds"]),
            run=run,
            options=dict(data.get("options") or {}),
            overrides={str(k): dict(v or {}) for k, v in (data.get("overrides") or {}).items()},
            out=data.get("out"),
        )
        config.cells()  # every cell's config is checked now, not when it runs
        return config

    @classmethod
    def load(cls, path: str | Path) -> SweepConfig:
        return cls.from_dict(read_config(path), str(path))

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "datasets": [dataclasses.asdict(d) for d in self.datasets],
            "algos": [dataclasses.asdict(a) for a in self.algos],
            "seeds": list(self.seeds),
            "run": self.run,
            "options": self.options,
            "overrides": self.overrides,
            "out": self.out,
        }

    def cells(self) -> list[Cell]:
        """Seed-major, so a stopped sweep has every algorithm at the first seeds."""
        overrides = self.overrides or {"": {}}
        cells = []
        for seed in self.seeds:
            for dataset in self.datasets:
                for entry in self.algos:
                    fields = field_names(entry.algo)
                    for name, extra in overrides.items():
                        common = {k: v for k, v in {**self.options, **extra}.items() if k in fields}
                        label = entry.label + (f"+{name}" if name else "")
                        options = {**common, **entry.options}
                        make_config(entry.algo, options)  # a wrong field or type stops it here
                        cell = Cell(dataset.spec, label, entry.algo, options, seed, dataset.env)
                        cell_config(cell, self)  # checks the run settings
                        cells.append(cell)
        return cells


def cell_config(cell: Cell, sweep: SweepConfig) -> RunConfig:
    return RunConfig.from_dict(
        {
            "tensorboard": False,
            **sweep.run,
            "algo": cell.algo,
            "dataset": cell.dataset,
            "seeds": [cell.seed],
            "options": cell.options,
            "parallel": "vmap",
            **({"env": cell.env} if cell.env else {}),
        }
    )


def cell_dir(out: Path, cell: Cell) -> Path:
    return out / cell.key


def prepare_cell(out: Path, cell: Cell, sweep: SweepConfig) -> Path:
    directory = cell_dir(out, cell)
    spec = {
        "sweep": sweep.name,
        "label": cell.label,
        "algo": cell.algo,
        "dataset": cell.dataset,
        "dataset_name": cell.dataset_name,
        "seed": cell.seed,
        "run": cell_config(cell, sweep).to_dict(),
    }
    if not (directory / CELL_FILE).exists():
        write_text(directory / CELL_FILE, yaml.safe_dump(spec, sort_keys=False))
    return directory


def run_cell(directory: str | Path) -> RunResult:
    """Train (or resume, or read back) the cell stored in ``directory``; its result."""
    directory = Path(directory)
    spec = yaml.safe_load((directory / CELL_FILE).read_text(encoding="utf-8"))
    result, _ = run_or_resume(RunConfig.from_dict(spec["run"]), directory, progress_bar=False)
    return result


def run_or_resume(
    config: RunConfig, out: Path, progress_bar: bool = True
) -> tuple[RunResult, bool]:
    """The result of ``config`` in ``out``: read back if finished, else trained (resumed if a
    checkpoint exists); and whether it was trained now."""
    from vaco.loop.train import train

    run_dir = RunDir(out)
    if run_dir.result.exists():
        return RunResult.read(run_dir.result), False
    resume = run_dir.config.exists() and run_dir.has_checkpoint()
    if run_dir.config.exists() and not resume:
        # stopped before its first checkpoint: nothing to keep
        for path in (run_dir.config, run_dir.dataset, run_dir.metrics):
            path.unlink(missing_ok=True)
    return train(config, out, resume=resume, progress_bar=progress_bar), True


def cell_line(cell: Cell, result: RunResult, seconds: float | None = None) -> str:
    entry = result.seed(cell.seed)
    if entry is None:
        shown = "no evaluation"
    elif entry.final.score is not None and entry.best.score is not None:
        shown = f"score {entry.final.score:.1f} (best {entry.best.score:.1f})"
    else:
        shown = f"return {entry.final.ret:.3f}"
    took = f", {seconds:.0f} s" if seconds is not None else ""
    return f"{cell.key}: {shown}{took}"


def cell_seconds(result: RunResult) -> float | None:
    """How long a finished cell took: its wall time, or its training time where that is
    longer (a resumed cell's wall time counts only its last start; training time adds up)."""
    times = [t for t in (result.wall_time_s, result.train_time_s) if t is not None]
    return max(times) if times else None


def expected_seconds(root: Path, cells: list[Cell]) -> dict[str, float | None]:
    """Each cell's expected time: the median `cell_seconds` of the finished cells under
    ``root`` with its label and dataset, else with its label, else None (no estimate)."""
    by_pair: dict[tuple[str, str], list[float]] = {}
    for path in sorted(root.glob("*/*/seed*/result.json")):
        seconds = cell_seconds(RunResult.read(path))
        if seconds is not None:
            pair = (path.parents[2].name, path.parents[1].name)
            by_pair.setdefault(pair, []).append(seconds)
    expected: dict[str, float | None] = {}
    for cell in cells:
        same = by_pair.get((cell.dataset_name, cell.label))
        if not same:
            same = [t for (_, label), ts in by_pair.items() if label == cell.label for t in ts]
        expected[cell.key] = statistics.median(same) if same else None
    return expected


def run_sweep(
    sweep: SweepConfig,
    out: str | Path | None = None,
    workers: int | None = None,
    ray_address: str | None = None,
    progress_bar: bool = True,
    max_retries: int = 2,
    log: Callable[[str], None] = print,
    gpus_per_cell: float = 0.0,
    on_done: Callable[[Cell, Path], None] | None = None,
    select: Callable[[Cell], bool] | None = None,
    hours: float | None = None,
) -> dict[str, Any]:
    """Run every unfinished cell of ``sweep`` into ``out`` (default: the config's ``out``,
    else runs/sweeps/NAME), locally or on Ray; ``on_done(cell, directory)`` is called as each
    cell finishes; with ``select``, only the cells it keeps run (the stored sweep.yaml is
    still the whole grid); with ``hours``, only the cells expected to finish within that
    many hours from now start (`expected_seconds`; a cell with no estimate starts), in
    the grid's order, a shorter cell taking a slot a longer one would overrun. Returns
    ``{"done": [cell keys], "failed": {cell key: message}, "left": [cell keys that would
    not have finished in time]}``."""
    if hours is not None and hours <= 0:
        raise VacoError(f"--hours {hours:g}: give the time left, a positive number of hours")
    if hours is not None and ray_address is not None:
        raise VacoError("--hours schedules local workers; on Ray, leave it out")
    deadline = None if hours is None else time.monotonic() + hours * 3600.0
    root = Path(out or sweep.out or f"runs/sweeps/{sweep.name}")
    write_text(root / SWEEP_FILE, yaml.safe_dump(sweep.to_dict(), sort_keys=False))
    cells = [c for c in sweep.cells() if select is None or select(c)]
    todo = [c for c in cells if not RunDir(cell_dir(root, c)).result.exists()]
    dirs = {c.key: prepare_cell(root, c, sweep) for c in todo}
    log(
        f"sweep {sweep.name}: {len(cells)} cells, {len(cells) - len(todo)} done, {len(todo)} to run"
    )
    bar = None
    if progress_bar:
        from tqdm import tqdm

        bar = tqdm(total=len(cells), initial=len(cells) - len(todo), unit="cell", file=sys.stderr)
        log = bar.write
    report: dict[str, Any] = {"done": [], "failed": {}, "left": [], "out": str(root)}

    def finished(cell: Cell, result: RunResult | None, error: str | None, took: float) -> None:
        if result is not None:
            report["done"].append(cell.key)
            log(cell_line(cell, result, took))
            if on_done is not None:
                on_done(cell, dirs[cell.key])
        else:
            report["failed"][cell.key] = error
            log(f"{cell.key}: FAILED: {error}")
        if bar is not None:
            bar.update(1)

    try:
        if ray_address is not None:
            run_on_ray(todo, dirs, ray_address, max_retries, finished, gpus_per_cell)
        else:
            expected = expected_seconds(root, todo) if deadline is not None else {}
            report["left"] = run_locally(
                todo, dirs, workers, max_retries, finished, deadline, expected
            )
    finally:
        if bar is not None:
            bar.close()
    return report


def live_worker(directory: Path) -> int | None:
    """The pid in DIR/worker.pid when that process is alive and is a vaco worker on DIR,
    another sweep's (two grids given overlapping cells), else None. Linux's /proc says what
    the process runs; elsewhere this finds none."""
    try:
        pid = int((directory / WORKER_PID).read_text())
        proc = Path(f"/proc/{pid}")
        words = [w.decode(errors="replace") for w in (proc / "cmdline").read_bytes().split(b"\0")]
        cwd = Path(os.readlink(proc / "cwd"))
    except (OSError, ValueError):
        return None
    target = directory.resolve()
    on_cell = any(w and (cwd / w).resolve() == target for w in words)
    return pid if "vaco.worker" in words and on_cell else None


def run_locally(
    cells: list[Cell],
    dirs: dict[str, Path],
    workers: int | None,
    max_retries: int,
    finished: Callable[[Cell, RunResult | None, str | None, float], None],
    deadline: float | None = None,
    expected: dict[str, float | None] | None = None,
) -> list[str]:
    """Cells side by side, one single-threaded process per core (``workers`` of them, pinned
    one to each core only when they fill the machine: `slot_cores`); a cell
    whose process is killed by a signal is started again (it resumes from its checkpoint).
    With ``deadline`` (`time.monotonic`), a cell whose ``expected`` seconds would end past
    it is not started; returns those cells' keys."""
    from vaco.loop.parallel import exited, slot_cores, start_worker, worker_error

    available = usable_cores()
    slots = workers or len(available)
    cores = slot_cores(slots, available)
    queue = list(cells)
    running: dict[int, tuple[Cell, float]] = {}
    procs: dict[int, subprocess.Popen[bytes]] = {}
    tries: dict[str, int] = {}
    takes = expected or {}
    left: set[str] = set()
    while queue or running:
        free = [s for s in range(slots) if s not in running]
        if deadline is not None:  # time only runs out: a cell that does not fit now never will
            now = time.monotonic()
            left |= {c.key for c in queue if now + (takes.get(c.key) or 0.0) > deadline}
            queue = [c for c in queue if c.key not in left]
        while queue and free:
            cell = queue.pop(0)
            directory = dirs[cell.key]
            if (other := live_worker(directory)) is not None:
                busy = (
                    f"another sweep's worker (pid {other}) is running this cell; left to it, "
                    "run the sweep again once it ends"
                )
                finished(cell, None, busy, 0.0)
                continue
            slot = free.pop(0)
            procs[slot] = start_worker(directory, cores[slot], "--cell")
            write_text(directory / WORKER_PID, f"{procs[slot].pid}\n")
            running[slot] = (cell, time.perf_counter())
        for slot, code in exited(procs).items():
            cell, started = running.pop(slot)
            directory = dirs[cell.key]
            took = time.perf_counter() - started
            if code == 0:
                finished(cell, RunResult.read(RunDir(directory).result), None, took)
            elif code < 0 and tries.get(cell.key, 0) < max_retries:
                tries[cell.key] = tries.get(cell.key, 0) + 1
                queue.insert(0, cell)  # killed by a signal: resume it first
            else:
                finished(cell, None, worker_error(directory, f"exit {code}"), took)
    return [c.key for c in cells if c.key in left]  # in the grid's order


def run_on_ray(
    cells: list[Cell],
    dirs: dict[str, Path],
    address: str,
    max_retries: int,
    finished: Callable[[Cell, RunResult | None, str | None, float], None],
    gpus_per_cell: float = 0.0,
) -> None:
    """Each cell a Ray task of one CPU and ``gpus_per_cell`` GPUs (``max_retries``: Ray starts
    a task again when its worker dies, and the cell resumes from its checkpoint). Cell
    directories must be on a filesystem every node sees."""
    try:
        import ray
    except ImportError as exc:
        raise VacoError("Ray is not installed; pip install 'vaco[ray]'") from exc
    from vaco.loop.parallel import SINGLE_THREAD_FLAGS

    if not ray.is_initialized():
        if address == "local":
            # Ray starts its workers at niceness 15, to yield to its own services and to any
            # other process; the cells then crawl on a busy machine, where `vaco sweep`'s own
            # workers run at 0 (importing JAX in a Ray worker beside three busy processes:
            # 37.6 s at 15, 2.2 s at 0). A cluster's workers keep the cluster's setting.
            ray.init(
                num_cpus=len(usable_cores()),
                include_dashboard=False,
                log_to_driver=False,
                _system_config={"worker_niceness": 0},
            )
        else:
            ray.init(address=address, log_to_driver=False)
    env = {} if gpus_per_cell else {"env_vars": {"XLA_FLAGS": SINGLE_THREAD_FLAGS}}
    task = ray.remote(num_cpus=1, num_gpus=gpus_per_cell, max_retries=max_retries, runtime_env=env)(
        _ray_cell
    )
    started = time.perf_counter()
    pending = {task.remote(str(dirs[c.key])): c for c in cells}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            cell = pending.pop(ref)
            try:
                result = RunResult.from_dict(ray.get(ref))
                finished(cell, result, None, time.perf_counter() - started)
            except Exception as exc:  # a task that failed for good carries its error
                finished(
                    cell, None, str(exc).strip().splitlines()[-1], time.perf_counter() - started
                )


def _ray_cell(directory: str) -> dict[str, Any]:
    """A Ray task's return value: the result as plain data."""
    return run_cell(directory).to_dict()


def compare(
    algos: list[str],
    base: RunConfig,
    out: str | Path,
    progress_bar: bool = True,
    log: Callable[[str], None] | None = None,
) -> list[RunResult]:
    """Train every algorithm in ``algos`` with ``base``'s dataset, seeds and budget, into
    ``out/ALGO``; returns their results in order."""
    results = []
    for algo in algos:
        config = RunConfig.from_dict({**base.to_dict(), "algo": algo})
        if log is not None and not RunDir(Path(out) / algo).result.exists():
            log(f"training {algo} ({len(config.seeds)} seeds)...")
        result, _ = run_or_resume(config, Path(out) / algo, progress_bar)
        results.append(result)
    return results

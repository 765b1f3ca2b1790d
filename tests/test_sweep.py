"""Tier 2: `vaco sweep` locally and on a local Ray, with a worker killed mid-cell."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from vaco.checkpoint import PROGRESS_KEY, read_progress
from vaco.errors import VacoError
from vaco.results import RunResult
from vaco.sweep import Cell, SweepConfig, expected_seconds, live_worker, prepare_cell, run_sweep

GRID: dict[str, Any] = {
    "name": "tiny",
    "datasets": ["projectile"],
    "algos": ["bc", {"label": "vaco-r5", "algo": "vaco", "options": {"weight_ratio": 5}}],
    "seeds": [0],
    "run": {"steps": 300, "chunk": 50, "eval_every": 100, "eval_episodes": 5},
    "options": {"hidden": 32, "batch_size": 64},
}


def outputs(root: Path) -> dict[str, Any]:
    """Every cell's per-seed result, metrics rows and final parameters."""
    out = {}
    for result in sorted(root.glob("*/*/seed*/result.json")):
        cell = result.parent
        rows = [json.loads(x) for x in (cell / "metrics.jsonl").read_text().splitlines()]
        with np.load(cell / "checkpoint.npz") as ckpt:
            params = {k: ckpt[k].tolist() for k in ckpt.files if k != PROGRESS_KEY}
        out[str(cell.relative_to(root))] = (
            json.loads(result.read_text())["per_seed"],
            rows,
            params,
        )
    return out


def test_sweep_with_a_killed_worker_equals_a_clean_sweep(tmp_path: Path) -> None:
    config = tmp_path / "grid.yaml"
    config.write_text(yaml.safe_dump(GRID))
    killed_root = tmp_path / "killed"
    sweep = subprocess.Popen(
        [sys.executable, "-m", "vaco.cli", "sweep", str(config), "--out", str(killed_root)]
        + ["--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    cell = killed_root / "projectile" / "vaco-r5" / "seed0"
    deadline, killed = time.time() + 180, False
    while time.time() < deadline and sweep.poll() is None and not killed:
        ckpt, pid = cell / "checkpoint.npz", cell / "worker.pid"
        if ckpt.exists() and pid.exists():
            step = read_progress(ckpt)["global_step"]
            if step >= 100:  # mid-cell: in the value phase or early in the bi-level one
                os.kill(int(pid.read_text()), signal.SIGKILL)
                killed = True
        time.sleep(0.05)
    assert killed, "the cell finished before it could be killed"
    log, _ = sweep.communicate(timeout=300)
    assert sweep.returncode == 0, log
    assert "projectile/vaco-r5/seed0: score" in log and "projectile/bc/seed0: score" in log
    clean_root = tmp_path / "clean"
    report = run_sweep(SweepConfig.from_dict(GRID), clean_root, progress_bar=False, log=print)
    assert sorted(report["done"]) == ["projectile/bc/seed0", "projectile/vaco-r5/seed0"]
    killed_out, clean_out = outputs(killed_root), outputs(clean_root)
    assert sorted(killed_out) == sorted(clean_out) and len(clean_out) == 2
    assert killed_out == clean_out
    stored = yaml.safe_load((cell / "config.yaml").read_text())
    assert stored["algorithm"]["weight_ratio"] == 5 and stored["algorithm"]["hidden"] == 32
    # a second start finds every cell finished
    again = run_sweep(SweepConfig.from_dict(GRID), clean_root, progress_bar=False, log=print)
    assert again["done"] == [] and again["failed"] == {}


@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs Linux's /proc")
def test_a_cell_another_sweeps_worker_is_running_is_left_to_it(tmp_path: Path) -> None:
    sweep = SweepConfig.from_dict({**GRID, "algos": ["bc"]})
    (cell,) = sweep.cells()
    directory = prepare_cell(tmp_path, cell, sweep)
    (directory / "worker.pid").write_text(f"{os.getpid()}\n")
    assert live_worker(directory) is None  # a live process, but not a worker on this cell
    # a process whose command line reads as this cell's worker
    code = "import time; print('up', flush=True); time.sleep(60)"
    args = ["-c", code, "vaco.worker", "--cell", str(directory)]
    other = subprocess.Popen([sys.executable, *args], stdout=subprocess.PIPE, text=True)
    try:
        assert other.stdout is not None and other.stdout.readline() == "up\n"  # it has exec'd
        (directory / "worker.pid").write_text(f"{other.pid}\n")
        assert live_worker(directory) == other.pid
        report = run_sweep(sweep, tmp_path, progress_bar=False, log=print)
        assert report["done"] == []
        assert f"worker (pid {other.pid}) is running this cell" in report["failed"][cell.key]
        assert not (directory / "checkpoint.npz").exists()
    finally:
        other.kill()
        other.communicate()  # reaps it and closes its pipe
    assert live_worker(directory) is None  # it ended: the next sweep runs the cell


def test_sweep_on_a_local_ray(tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    grid = {**GRID, "algos": ["bc"], "run": {"steps": 40, "chunk": 20, "eval_episodes": 3}}
    # a local Ray cluster is several processes (GCS, raylet, workers): not all on the one core
    # this test worker is pinned to (conftest)
    from conftest import ALL_CORES

    pinned = os.sched_getaffinity(0) if ALL_CORES else None
    if pinned is not None:
        os.sched_setaffinity(0, ALL_CORES)
    try:
        report = run_sweep(
            SweepConfig.from_dict(grid), tmp_path, ray_address="local", progress_bar=False
        )

        # its workers run at the priority of `vaco sweep`'s own, not Ray's default of 15
        def niceness_of_a_worker() -> int:
            return os.nice(0)

        niceness = ray.get(ray.remote(num_cpus=1)(niceness_of_a_worker).remote())
    finally:
        ray.shutdown()
        if pinned is not None:
            os.sched_setaffinity(0, pinned)
    assert report["done"] == ["projectile/bc/seed0"] and report["failed"] == {}
    result = json.loads((tmp_path / "projectile" / "bc" / "seed0" / "result.json").read_text())
    assert result["algo"] == "bc" and result["seeds"] == [0]
    assert niceness == 0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"algos": ["nope"]}, "unknown algorithm 'nope'"),
        ({"grid": 1}, "unknown keys"),
        ({"seeds": []}, "'seeds' is missing"),
        ({"run": {"algo": "bc"}}, "run.algo is set by the grid"),
        ({"run": {"steps": 0}}, "steps must be at least 1"),
        ({"options": {"hidden": "wide"}}, "option hidden='wide' for bc must be of type int"),
        (
            {"algos": [{"label": "v", "algo": "vaco", "options": {"meta_lr": "fast"}}]},
            "option meta_lr='fast' for vaco must be of type float",
        ),
    ],
)
def test_bad_sweep_configs_are_refused_before_anything_runs(
    change: dict[str, Any], message: str
) -> None:
    with pytest.raises(VacoError, match=message):
        SweepConfig.from_dict({**GRID, **change})


def test_every_shipped_sweep_config_loads() -> None:
    configs = sorted((Path(__file__).parents[1] / "configs").glob("*.yaml"))
    assert len(configs) >= 7
    for path in configs:
        assert SweepConfig.load(path).cells(), path.name


def test_a_sweep_restricted_to_some_cells_keeps_the_whole_grid(tmp_path: Path) -> None:
    """benchmarks/grid.py --labels/--cells: only those cells run, sweep.yaml stays the whole
    grid, and the next run skips what is done."""
    sweep = SweepConfig.from_dict({**GRID, "run": {**GRID["run"], "steps": 50, "eval_every": 0}})
    report = run_sweep(
        sweep, tmp_path, progress_bar=False, log=print, select=lambda c: c.label == "bc"
    )
    assert report["done"] == ["projectile/bc/seed0"] and not report["failed"]
    assert not (tmp_path / "projectile" / "vaco-r5" / "seed0" / "result.json").exists()
    stored = yaml.safe_load((tmp_path / "sweep.yaml").read_text())
    assert [a["label"] for a in stored["algos"]] == ["bc", "vaco-r5"]
    again = run_sweep(
        sweep, tmp_path, progress_bar=False, log=print, select=lambda c: c.label == "bc"
    )
    assert again["done"] == []


def finished_cell(root: Path, key: str, wall: float, train: float) -> None:
    """A result.json as a finished cell leaves it, with only the times that matter here."""
    result = RunResult(
        algo="bc",
        dataset="projectile",
        env_id=None,
        seeds=[0],
        wall_time_s=wall,
        train_time_s=train,
    )
    (root / key).mkdir(parents=True)
    (root / key / "result.json").write_text(json.dumps(result.to_dict()))


def test_a_sweep_with_hours_left_starts_only_the_cells_that_fit(tmp_path: Path) -> None:
    """--hours: a cell is expected to take what its finished peers took (same label and
    dataset, else same label); one that would end past the limit is left, never started."""
    finished_cell(tmp_path, "projectile/bc/seed0", wall=60.0, train=50.0)
    # resumed: its wall time counts only its last start, its training time all of them
    finished_cell(tmp_path, "projectile/vaco-r5/seed0", wall=1800.0, train=7300.0)
    finished_cell(tmp_path, "other/vaco-r5/seed0", wall=100.0, train=90.0)
    cell = {"algo": "vaco", "options": {}, "seed": 1}
    cells = [
        Cell(dataset="projectile", label="vaco-r5", **cell),
        Cell(dataset="third", label="vaco-r5", **cell),
        Cell(dataset="third", label="td3", **cell),
    ]
    assert expected_seconds(tmp_path, cells) == {
        "projectile/vaco-r5/seed1": 7300.0,
        "third/vaco-r5/seed1": (7300.0 + 100.0) / 2,  # no peer on its dataset: the label's median
        "third/td3/seed1": None,
    }
    sweep = SweepConfig.from_dict({**GRID, "seeds": [0, 1], "run": {**GRID["run"], "steps": 50}})
    report = run_sweep(
        sweep, tmp_path, progress_bar=False, log=print, select=lambda c: c.seed == 1, hours=0.5
    )
    assert report["done"] == ["projectile/bc/seed1"] and not report["failed"]
    assert report["left"] == ["projectile/vaco-r5/seed1"]
    assert not list((tmp_path / "projectile" / "vaco-r5" / "seed1").glob("checkpoint*"))
    with pytest.raises(VacoError, match="positive number of hours"):
        run_sweep(sweep, tmp_path, progress_bar=False, hours=0)
    with pytest.raises(VacoError, match="on Ray, leave it out"):
        run_sweep(sweep, tmp_path, ray_address="local", progress_bar=False, hours=1)

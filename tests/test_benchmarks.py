"""Tier 2: the benchmark scripts still run (at tiny sizes), so they do not rot unseen."""

from __future__ import annotations

import importlib
import json
import subprocess
from pathlib import Path

import pytest


@pytest.mark.parametrize(
    "name",
    [
        "throughput",
        "behaviour",
        "projectile",
        "meta_weights",
        "weight_study",
        "report",
        "gpu",
        "domains",
        "levers",
        "physics",
        "grid",
        "signal_study",
        "pixels",
    ],
)
def test_benchmark_modules_import(name: str) -> None:
    importlib.import_module(f"benchmarks.{name}")


def test_gpu_benchmark_runs_tiny_on_cpu(tmp_path: Path) -> None:
    from benchmarks import gpu

    path = gpu.main(["--tiny", "--out", str(tmp_path / "gpu.json")])
    report = json.loads(path.read_text())
    assert report["tiny"] and report["commit"] and report["machine"]
    assert {r["case"] for r in report["updates_per_s"]} == set(gpu.TINY_CASES)
    assert all(r["updates_per_s_per_seed"] > 0 for r in report["updates_per_s"])
    assert [(r["seeds"], r["updates"]) for r in report["vaco_runs"]] == [(2, 40)]
    assert report["evaluation"][0]["episodes"] == 2
    assert report["pixels"]["updates_per_s"]["bc"] > 0


def test_pixels_benchmark_runs_tiny(tmp_path: Path) -> None:
    from benchmarks import pixels

    argv = ["--transitions", "1000", "--size", "24", "--batch", "16", "--updates", "2"]
    argv += ["--speed-reps", "1", "--speed-algos", "bc,td3bc", "--reps", "2"]
    pixels.main([*argv, "--out", str(tmp_path / "p.json")])
    report = json.loads((tmp_path / "p.json").read_text())
    assert report["transitions"] == 1000 and report["frames_mb"] > 0
    # read in place: the process grew by the frames, not by stacked copies of them
    grown = report["rss_after_read_mb"] - report["rss_before_read_mb"]
    assert grown < report["stacked_copies_would_need_mb"]
    rates = report["speed"]["updates_per_s"]
    assert set(rates) == {"bc", "td3bc", "encoder only"} and min(rates.values()) > 0
    assert report["speed"]["encoder_share_drqbc"] > 0


def test_domains_benchmark_runs_tiny(tmp_path: Path) -> None:
    from benchmarks import domains

    path = domains.main(["--tiny", "--out", str(tmp_path / "domains.json")])
    report = json.loads(path.read_text())
    assert {(r["task"], r["update"]) for r in report["updates"]} == {
        (t, "iql") for t in ("hopper (reference)", "pen")
    }
    assert all(r["updates_per_s"] > 0 for r in report["updates"])
    (pen,) = report["evaluation"]
    assert pen["env_id"] == "AdroitHandPen-v1" and pen["episodes"] == 2
    assert pen["env_steps"] == 2 * 20 and pen["env_seconds"] > 0


def test_physics_benchmark_runs_tiny(tmp_path: Path) -> None:
    from benchmarks import physics

    path = physics.main(["--steps", "3", "--passes", "1", "--out", str(tmp_path / "p.json")])
    report = json.loads(path.read_text())
    assert set(report["seconds"]) == {
        "gymnasium",
        "mj_step",
        "rollout, 1 thread",
        "rollout, 2 threads",
    }
    assert all(v > 0 for v in report["seconds"].values())
    # after one step the batched physics still starts from the same state as sequential stepping
    assert report["max_state_drift_after_step"]["1"] < 1e-9


def test_grid_commits_a_finished_cell_and_nothing_else(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from benchmarks.grid import COMMITTED, commit_cell, zoo_name
    from vaco.recording import zoo
    from vaco.sweep import Cell

    # the grid's datasets are the files `vaco data record` writes for the zoo's tiers
    assert zoo_name(Path("datasets/Walker2d-v5-medium-replay.hdf5")) == "walker2d-medium-replay-v5"
    assert zoo.parse_name(zoo_name(Path("Hopper-v5-medium-expert.hdf5")) or "") == (
        "Hopper-v5",
        "medium-expert",
    )
    assert zoo_name(Path("hopper_medium-v2.hdf5")) is None

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=tmp_path, capture_output=True, text=True, check=True
        ).stdout

    git("init", "-q")
    git("config", "user.email", "test@example.com")
    git("config", "user.name", "test")
    (tmp_path / "other.txt").write_text("work in progress\n")
    git("add", "other.txt")  # staged work of someone else stays staged and uncommitted
    cell = Cell("data/Hopper-v5-medium-expert.hdf5", "bc", "bc", {}, 0)
    directory = tmp_path / "grid" / cell.key
    directory.mkdir(parents=True)
    (tmp_path / "grid" / "sweep.yaml").write_text("name: g\n")
    for name in (*COMMITTED, "checkpoint.npz", "policy_seed0.npz", "worker.log"):
        (directory / name).write_text(name)
    monkeypatch.chdir(tmp_path / "grid")
    commit_cell(cell, directory.relative_to(tmp_path / "grid"))
    committed = set(git("show", "--name-only", "--format=", "HEAD").split())
    assert committed == {f"grid/{cell.key}/{n}" for n in COMMITTED} | {"grid/sweep.yaml"}
    assert cell.key in git("log", "-1", "--format=%s")
    assert git("diff", "--cached", "--name-only").split() == ["other.txt"]


def test_grid_selects_cells_by_label_and_key_pattern() -> None:
    from benchmarks.grid import selection
    from vaco.errors import VacoError
    from vaco.sweep import SweepConfig

    sweep = SweepConfig.from_dict(
        {
            "name": "g",
            "datasets": ["d/Hopper-v5-medium-expert.hdf5", "d/Walker2d-v5-medium-expert.hdf5"],
            "algos": ["bc", "iql"],
            "seeds": [0, 1, 2],
        }
    )
    assert selection(sweep, "", "") is None
    keep = selection(sweep, "bc", "Hopper-*/*/seed[12]")
    assert keep is not None
    assert [c.key for c in sweep.cells() if keep(c)] == [
        "Hopper-v5-medium-expert/bc/seed1",
        "Hopper-v5-medium-expert/bc/seed2",
    ]
    with pytest.raises(VacoError, match="matches no cell"):
        selection(sweep, "", "Ant-*")
    with pytest.raises(VacoError, match="not in the grid"):
        selection(sweep, "cql", "")

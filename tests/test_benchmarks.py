"""Tier 2: the benchmark scripts still run (at tiny sizes), so they do not rot unseen."""

from __future__ import annotations

import importlib
import json
import subprocess
from pathlib import Path

import numpy as np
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
        "weight_fit",
        "weight_families",
        "resample_by_weights",
    ],
)
def test_benchmark_modules_import(name: str) -> None:
    importlib.import_module(f"benchmarks.{name}")


def test_weight_family_keeps_its_bound_and_judges_by_point_3s_floors() -> None:
    from benchmarks.weight_families import family_weights, passes

    rng = np.random.default_rng(0)
    state, advantage = rng.normal(size=2000), rng.standard_exponential(2000)
    w = family_weights(state, advantage, 4.0, 2.0, 20.0)
    assert abs(w.mean() - 1.0) < 1e-5 and w.max() / w.min() <= 20.0 * (1 + 1e-5)
    assert w.max() / w.min() > 19.0  # a spread this wide reaches both ends of the bound
    flat = family_weights(state, advantage, 0.0, 1.0, 1000.0)
    assert np.corrcoef(flat, advantage)[0, 1] > 0.5  # g = 0: a function of the advantage only
    ranked = {"tier_shares": {"expert": 0.66, "medium": 0.34}, "pearson_episode_weight_return": 0.5}
    assert passes(ranked)
    assert not passes(ranked | {"tier_shares": {"expert": 0.64, "medium": 0.36}})
    assert not passes({"tier_shares": {}, "pearson_episode_weight_return": 0.49})


def test_a_member_applied_batch_by_batch_and_set_against_sharper_weights() -> None:
    """`weight_families --member`: the member is standardised and bounded within each
    training-sized batch (as bc-state-adv applies it), and a weighting twice as sharp reads
    as a slope of 2 on it, with its log weights in the member's order."""
    from benchmarks import weight_families
    from benchmarks.weight_families import against_member, batchwise_member
    from vaco.analysis.scoring import effective_share
    from vaco.analysis.weights import batch_rows
    from vaco.data import load_dataset

    dataset = load_dataset("projectile-medium-expert")
    n = dataset.n_transitions
    rng = np.random.default_rng(1)
    state, advantage = rng.normal(size=n), rng.normal(size=n)
    member = batchwise_member(state, advantage, 2.0, 1.0, 0.0, 100)
    for idx in batch_rows(n, 100):
        logit = 2.0 * (state[idx] - state[idx].mean()) / state[idx].std()
        logit += (advantage[idx] - advantage[idx].mean()) / advantage[idx].std()
        assert np.allclose(member[idx], np.exp(logit) / np.exp(logit).mean(), rtol=1e-3)
    sharper = member**2 / np.mean(member**2)
    rows = {"advantage": advantage, "policy_value": state}
    vs = against_member(sharper, member, rows, dataset.episode_ids, dataset)
    assert vs["pearson_log_weights"] == pytest.approx(1.0, abs=1e-6)
    assert vs["slope_log_own_on_log_member"] == pytest.approx(2.0, rel=1e-3)
    assert vs["member"]["effective_share"] > effective_share(sharper)
    assert weight_families.main(["cell", "--member", "4,2"]) == 2  # three numbers, or an error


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
    from benchmarks.grid import selection, used_datasets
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
    # only the selected cells' datasets are recorded and checked
    assert used_datasets(sweep, keep) == ["d/Hopper-v5-medium-expert.hdf5"]
    assert len(used_datasets(sweep, None)) == 2
    with pytest.raises(VacoError, match="matches no cell"):
        selection(sweep, "", "Ant-*")
    with pytest.raises(VacoError, match="not in the grid"):
        selection(sweep, "cql", "")


def test_grid_stops_on_a_dataset_that_is_not_the_committed_cells_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A grid continued elsewhere trains on the same data or not at all: a dataset whose
    summary differs from a committed cell's dataset.json stops it with one line, cells unrun."""
    import yaml

    from benchmarks.grid import check_same_data, main
    from vaco.data import load_dataset, write_hdf5
    from vaco.sweep import SweepConfig

    data = tmp_path / "toy.hdf5"
    write_hdf5(load_dataset("projectile"), data)
    grid = {"name": "g", "datasets": [str(data)], "algos": ["bc"], "seeds": [0, 1]}
    grid["out"] = str(tmp_path / "out")
    config = tmp_path / "g.yaml"
    config.write_text(yaml.safe_dump(grid))
    committed = tmp_path / "out" / "toy" / "bc" / "seed0"
    committed.mkdir(parents=True)
    summary = load_dataset(str(data)).summary()
    (committed / "dataset.json").write_text(json.dumps({"dataset": summary}))
    check_same_data(SweepConfig.load(config))  # the same recording: no complaint

    (committed / "dataset.json").write_text(
        json.dumps({"dataset": {**summary, "episodes": summary["episodes"] + 13}})
    )
    assert main([str(config)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "is not the recording the committed cells" in err
    assert f"episodes {summary['episodes']} against {summary['episodes'] + 13}" in err
    assert not (tmp_path / "out" / "toy" / "bc" / "seed1").exists()


def test_grid_filters_a_missing_best_episodes_file_from_its_tier(tmp_path: Path) -> None:
    from benchmarks.grid import record_missing
    from vaco.data import load_dataset, write_hdf5
    from vaco.errors import VacoError
    from vaco.sweep import SweepConfig

    source = load_dataset("projectile")
    write_hdf5(source, tmp_path / "toy.hdf5")
    best = tmp_path / "toy-best20.hdf5"
    record_missing(
        SweepConfig.from_dict({"name": "g", "datasets": [str(best)], "algos": ["bc"], "seeds": [0]})
    )
    kept = load_dataset(str(best))
    assert kept.n_episodes == int(0.2 * source.n_episodes)
    assert kept.episode_returns.min() >= np.quantile(source.episode_returns, 0.79)
    orphan = {
        "name": "g",
        "datasets": [str(tmp_path / "gone-best10.hdf5")],
        "algos": ["bc"],
        "seeds": [0],
    }
    with pytest.raises(VacoError, match="which is missing; record it first"):
        record_missing(SweepConfig.from_dict(orphan))


def test_blas_kernels_are_pinned_before_numpy_loads(monkeypatch: pytest.MonkeyPatch) -> None:
    """vaco asks OpenBLAS for one kernel family on x86-64 CPUs with AVX2 (vaco.blas), unless
    the caller chose one, and a recording stores the kernels it ran on."""
    import os
    import sys

    from vaco import blas

    monkeypatch.delenv(blas.CORETYPE, raising=False)
    monkeypatch.setattr(blas.platform, "machine", lambda: "arm64")
    blas.pin_kernels()
    assert blas.CORETYPE not in os.environ
    monkeypatch.setattr(blas.platform, "machine", lambda: "x86_64")
    monkeypatch.setattr(blas, "has_avx2", lambda: False)
    blas.pin_kernels()
    assert blas.CORETYPE not in os.environ
    monkeypatch.setattr(blas, "has_avx2", lambda: True)
    blas.pin_kernels()
    assert os.environ[blas.CORETYPE] == blas.PINNED
    monkeypatch.setenv(blas.CORETYPE, "SkylakeX")
    blas.pin_kernels()
    assert os.environ[blas.CORETYPE] == "SkylakeX"

    monkeypatch.undo()
    env = {k: v for k, v in os.environ.items() if k != blas.CORETYPE}
    shown = subprocess.run(
        [
            sys.executable,
            "-c",
            "import vaco, numpy; from vaco.provenance import recorded_with;"
            " print(recorded_with()['blas'])",
        ],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    if "openblas" in shown and blas.has_avx2():
        assert shown.endswith(blas.PINNED), shown


def test_resampling_by_weights_keeps_tier_shares_and_draws_only_weighted_rows(
    tmp_path: Path,
) -> None:
    """`resample_by_weights`: ``tiers`` spreads each tier's weight evenly over its rows;
    ``awr`` draws by IQL's weights; ``tiers-awr`` keeps ``tiers``' shares with IQL's order
    inside each; ``weights`` never draws a row of weight 0, and the draw is a loadable
    dataset."""
    from benchmarks.resample_by_weights import resample, row_probabilities
    from vaco.data import load_dataset, write_hdf5

    toy = load_dataset("projectile")
    index = np.arange(toy.n_transitions, dtype=np.float32)[:, None]  # a row's id, carried along
    source = toy.replace(observations=np.hstack([index, toy.observations[:, 1:]]))
    ids = source.episode_ids
    half = source.n_episodes // 2
    tier_names = np.where(np.arange(source.n_episodes) < half, "medium", "expert")
    weights = np.where(ids < half, 0.0, 1.0) + np.where(ids % 3 == 0, 2.0, 0.0)
    scores = {"transition_weight": weights, "episode_id": ids, "episode_tier": tier_names}
    even = row_probabilities(scores, "tiers")
    expert = ids >= half
    assert np.isclose(even.sum(), 1.0) and np.ptp(even[expert]) < 1e-12
    assert np.isclose(even[expert].sum(), weights[expert].sum() / weights.sum())
    advantage = np.where(ids % 2 == 0, 1.0, 0.0)  # IQL's weights: e^3 against 1
    scores["transition_advantage"] = advantage
    awr = row_probabilities(scores, "awr")
    assert np.isclose(awr[advantage == 1].max() / awr[advantage == 0].max(), np.exp(3.0))
    mixed = row_probabilities(scores, "tiers-awr")  # the tiers' shares, IQL's order inside
    assert np.isclose(mixed[expert].sum(), even[expert].sum())
    inside = expert & (advantage == 1)
    assert np.isclose(mixed[inside].max() / mixed[expert & (advantage == 0)].max(), np.exp(3.0))
    drawn = resample(source, row_probabilities(scores, "weights"), seed=0)
    assert drawn.n_transitions == source.n_transitions
    rows = drawn.observations[:, 0].astype(np.int64)
    assert (weights[rows] > 0).all() and (np.diff(rows) >= 0).all()
    assert len(np.unique(rows)) < len(rows)  # drawn with replacement
    back = load_dataset(str(write_hdf5(drawn, tmp_path / "drawn.hdf5")))
    np.testing.assert_array_equal(back.actions, drawn.actions)

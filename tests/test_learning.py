"""Tier 3: learning on problems whose answer is known (the projectile toy, Appendix I).

Budgets are small (64 hidden units, 2000 updates per phase); the paper-sized comparison is
benchmarks/projectile.py, with results in benchmarks/results/.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vaco.envs import projectile
from vaco.export import NumpyPolicy
from vaco.loop.run import RunConfig
from vaco.loop.train import train

SMALL = {"hidden": 64}
SEEDS = (0, 1, 2)


def fraction_of_optimum(run_dir: Path, seed: int) -> float:
    heights = projectile.test_heights(100)
    action = NumpyPolicy.load(run_dir / f"policy_seed{seed}.npz")(
        heights[:, None].astype(np.float32)
    )[:, 0]
    achieved = projectile.distance(heights, projectile.angle_from_action(action))
    return float(achieved.mean() / projectile.optimal_distance(heights).mean())


def train_in_child(runs: dict[str, RunConfig], root: Path) -> None:
    """Train each run into ``root/NAME``, one after another, in a child process at XLA's
    default optimisation level: these runs are bound by their thousands of updates, not by
    compiling, and level 0 runs them slower (see conftest; measured on the meta-weights run:
    82 s of CPU at level 0, 61 s at the default)."""
    from conftest import default_compile_env  # not at the top: the child must not set it

    root.mkdir(parents=True, exist_ok=True)
    spec = root / "runs.json"
    spec.write_text(json.dumps({name: run.to_dict() for name, run in runs.items()}))
    subprocess.run([sys.executable, __file__, str(spec)], env=default_compile_env(), check=True)


def projectile_run(algo: str) -> RunConfig:
    # the Q-maximising baselines train one seed: their margin over BC's best seed is 0.015
    # or more at every seed measured, and they are most of this fixture's cost
    seeds = SEEDS if algo in ("bc", "iql", "vaco") else SEEDS[:1]
    return RunConfig(
        algo=algo,
        seeds=seeds,
        steps=2000,
        chunk=1000,
        eval_episodes=100,
        # CQL: 4 sampled actions per state for its penalty, not 10 (most of its cost)
        options={**SMALL, **({"n_layers": 3, "n_actions": 4} if algo == "cql" else {})},
        tensorboard=False,
    )


@pytest.fixture(scope="module")
def projectile_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[float]]:
    """Every algorithm on the toy: each seed's fraction of the optimal distance. Its tests
    share one xdist group (see test_report's ``sweep_root``)."""
    root = tmp_path_factory.mktemp("projectile")
    runs = {algo: projectile_run(algo) for algo in ("bc", "iql", "vaco", "td3", "td3bc", "cql")}
    train_in_child(runs, root)
    return {
        algo: [fraction_of_optimum(root / algo, s) for s in run.seeds] for algo, run in runs.items()
    }


@pytest.mark.slow
@pytest.mark.xdist_group("projectile_runs")
def test_value_based_methods_beat_bc_on_projectile(projectile_runs: dict[str, list[float]]) -> None:
    bc, iql, vaco = (float(np.mean(projectile_runs[a])) for a in ("bc", "iql", "vaco"))
    # BC averages the four random angles per height; IQL and VACO use the learned Q.
    assert bc < 0.97
    assert iql > bc + 0.02
    assert vaco > bc + 0.02
    assert min(projectile_runs["vaco"]) > max(projectile_runs["bc"])


@pytest.mark.slow
@pytest.mark.xdist_group("projectile_runs")
def test_q_maximising_baselines_beat_bc_on_projectile(
    projectile_runs: dict[str, list[float]],
) -> None:
    # TD3, TD3+BC and CQL maximise the learned Q over a 1-D action the data covers well
    # (measured: 0.986-0.999 of the optimum against BC's 0.959-0.970)
    bc = max(projectile_runs["bc"])
    for algo in ("td3", "td3bc", "cql"):
        print(algo, projectile_runs[algo], "bc", projectile_runs["bc"])
        assert min(projectile_runs[algo]) > bc + 0.01, algo


@pytest.mark.slow
def test_meta_weights_stay_spread_and_rank_expert_data_higher(tmp_path: Path) -> None:
    from vaco.analysis.weights import pearson, study_run
    from vaco.data import load_dataset
    from vaco.loop.logs import read_metrics

    run = RunConfig(
        algo="vaco",
        dataset="projectile-medium-expert",
        seeds=(0, 1),
        steps=2000,
        chunk=500,
        eval_episodes=20,
        options=dict(SMALL),
        tensorboard=False,
    )
    train_in_child({"me": run}, tmp_path)
    data = load_dataset("projectile-medium-expert")
    quality = data.rewards / projectile.optimal_distance(data.observations[:, 0])
    expert = np.tile([True, True, False, False], data.n_transitions // 4)
    rows = read_metrics(tmp_path / "me" / "metrics.jsonl")
    for seed in run.seeds:
        ess = [r["train/weight_ess"] for r in rows if r["seed"] == seed and "train/weight_ess" in r]
        # no collapse at any point of the bi-level phase (softplus weights fell to 0.03 on
        # hopper-medium-expert; the bounded output's worst case at ratio 20 is about 0.18)
        assert len(ess) >= 4 and min(ess) > 0.3, ess
        w = study_run(tmp_path / "me", seed)["per_sample"]["weight"]
        share = w[expert].sum() / w.sum()
        print(
            f"seed {seed}: weight share on expert {share:.3f}, Pearson(weight, quality) {pearson(w, quality):+.3f}"
        )
        assert share > 0.75
        assert np.median(w[expert]) > np.median(w[~expert])


@pytest.mark.slow
def test_local_hypergradient_signal_ranks_the_expert_half(tmp_path: Path) -> None:
    """Issue 19's diagnostic on the projectile mixture: with no meta network, the per-sample
    signal VACO's meta_signal=local learns from ranks the expert launches above the medium
    ones at a trained BC policy (measured: AUROC 1.0 here; 1.0 with 256 hidden units and 3000
    steps, where the paper's raw signal gave 0.60)."""
    from benchmarks.signal_study import study

    runs = {
        algo: RunConfig(
            algo=algo,
            dataset="projectile-medium-expert",
            seeds=(0,),
            steps=1500,
            chunk=1500,
            eval_episodes=5,
            options=dict(SMALL),
            tensorboard=False,
        )
        for algo in ("iql", "bc")
    }
    train_in_child(runs, tmp_path)
    result = study(str(tmp_path / "iql"), str(tmp_path / "bc"), batches=7)
    at_bc = result["at_policy"]["bc"]
    print(
        {name: round(at_bc[name]["auroc_expert"], 3) for name in ("raw", "local", "weighted", "q")}
    )
    assert at_bc["local"]["auroc_expert"] > 0.9


if __name__ == "__main__":  # train_in_child's child process: RUNS_JSON
    spec = Path(sys.argv[1])
    for name, stored in json.loads(spec.read_text()).items():
        train(RunConfig.from_dict(stored), spec.parent / name, progress_bar=False)

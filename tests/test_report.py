"""Tier 2: `vaco report` from real run outputs, and `vaco data score` on known tiers."""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import write_d4rl_file

from vaco.analysis.report import PAPER_TABLES, paper_scores, paper_table, task_name
from vaco.analysis.scoring import auroc
from vaco.cli import main
from vaco.errors import VacoError
from vaco.results import Point, RunResult, SeedResult
from vaco.sweep import SweepConfig, run_sweep

TINY = {"hidden": 16, "batch_size": 32}


@pytest.fixture(scope="module")
def sweep_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Six tiny cells. Its tests share `xdist_group("sweep_root")`, so under the Makefile's
    ``--dist loadgroup`` one worker builds it rather than each worker that runs one."""
    root = tmp_path_factory.mktemp("report") / "runs"
    grid = {
        "name": "report-test",
        "datasets": ["projectile-medium-expert"],
        "algos": ["vaco", "bc-awr", "vaco-no-q"],
        "seeds": [0, 1],
        "run": {"steps": 60, "chunk": 30, "eval_episodes": 5},
        "options": TINY,
    }
    report = run_sweep(SweepConfig.from_dict(grid), root, progress_bar=False, log=print)
    assert not report["failed"]
    return root


def test_task_names_match_the_paper_tables() -> None:
    assert task_name("Hopper-v5-medium-replay") == "hopper-medium-replay"
    assert task_name("hopper_medium_expert-v2") == "hopper-medium-expert"
    assert task_name("walker2d-expert-v2") == "walker2d-expert"
    assert task_name("D4RL_door_human-v2") == "door-human"
    assert task_name("D4RL_antmaze_umaze-diverse-v1") == "antmaze-umaze-diverse"
    assert task_name("projectile") is None
    assert task_name("v-d4rl/main/walker_walk/medium_expert/84px") == "walker-walk-medium-expert"
    # a sweep's cell name for that folder
    assert task_name("datasets_vd4rl_walker_walk_medium_expert_84px") == "walker-walk-medium-expert"
    assert task_name("datasets_vd4rl_cheetah_run_medium_replay_64px") == "cheetah-run-medium-replay"
    # Table 6 has walker-walk's medium and expert tiers; medium-expert is not in it
    assert paper_table("datasets_vd4rl_walker_walk_medium_84px") == 6
    assert PAPER_TABLES[6].startswith("Table 6")
    assert paper_table("datasets_vd4rl_walker_walk_medium_expert_84px") is None
    cited = paper_scores()
    assert cited[("hopper-medium-replay", "VACO")]["score"] == 102.3
    assert cited[("hopper-medium-replay", "VACO")]["std"] == 7.1
    assert cited[("antmaze-umaze", "BC")] == {
        "table": 2,
        "row": "BC",
        "task": "antmaze-umaze",
        "score": 65.0,
    }


@pytest.mark.xdist_group("sweep_root")
def test_report_is_computed_from_the_runs(sweep_root: Path) -> None:
    out = sweep_root.parent / "report"
    assert main(["report", str(sweep_root), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    # the report says which VACO path each column ran
    path = "outer_states=data, meta_signal=paper, action_term=1.0, schedule=two-phase"
    assert f"- vaco: `vaco`; options batch_size=32, hidden=16; {path}" in text
    # the table's numbers are the seeds' final scores, recomputed here
    for label in ("vaco", "bc-awr", "vaco-no-q"):
        results = [
            RunResult.read(
                sweep_root / "projectile-medium-expert" / label / f"seed{s}" / "result.json"
            ).per_seed[s]
            for s in (0, 1)
        ]
        finals = [r.final.score for r in results]
        assert f"{np.mean(finals):.1f} ± {np.std(finals):.1f} (n=2)" in text
        last3 = [r.last3.score for r in results if r.last3 is not None]
        assert all(
            r.last3 is not None and r.last3.evaluations == 1 for r in results
        )  # one evaluation per run
        assert f"{np.mean(last3):.1f} ± {np.std(last3):.1f} (n=2)" in text.split("last three")[1]
    # with two seeds a pair of methods is decided when it differs by more than 2 s.e.
    decided = text.split("## Which comparisons the seeds decide")[1].split("##")[0]
    assert "| projectile-medium-expert | bc-awr - vaco |" in decided
    # Table 1's layout: a dataset per row, a method per column
    header = next(line for line in text.splitlines() if line.startswith("| dataset |"))
    assert header.split("|")[2:5] == [" bc-awr ", " vaco ", " vaco-no-q "]
    rows = list(csv.DictReader((out / "scores.csv").open()))
    assert {r["algorithm"] for r in rows} == {"vaco", "bc-awr", "vaco-no-q"}
    assert all(r["run_commits"] and r["machines"] and r["seeds"] == "2" for r in rows)
    # Figures 3 and 4 compare with full VACO: the percent difference per dataset
    vaco = float(next(r["final_mean"] for r in rows if r["algorithm"] == "vaco"))
    awr = float(next(r["final_mean"] for r in rows if r["algorithm"] == "bc-awr"))
    assert f"{100 * (awr - vaco) / abs(vaco):+.1f}%" in text
    for figure in ("figure3.png", "figure4.png", "loops.png"):
        assert (out / figure).read_bytes()[:4] == b"\x89PNG"
    assert len(list(out.glob("weights-*.png"))) == 2  # Appendix F/G, one per VACO seed
    assert "Pearson(w, Q)" in text and "commit" in text


def test_paper_numbers_stand_beside_ours(tmp_path: Path) -> None:
    """A D4RL-named hopper file: the report finds Table 1's IQL number for its task."""
    path = tmp_path / "hopper_medium-v2.hdf5"
    write_d4rl_file(path, [30, 30, 30], timeout_eps={0, 1, 2}, obs_dim=11, act_dim=3, next_obs=True)
    run = tmp_path / "runs" / "iql"
    args = ["train", "iql", "--dataset", str(path), "--env", "Hopper-v5", "--steps", "20"]
    args += ["--chunk", "20", "--seeds", "0", "--eval-episodes", "2", "--no-tensorboard"]
    assert main([*args, "--hidden", "16", "--out", str(run), "--quiet"]) == 0
    assert main(["report", str(tmp_path / "runs"), "--no-studies"]) == 0
    rows = list(csv.DictReader((tmp_path / "runs" / "report" / "scores.csv").open()))
    assert rows[0]["task"] == "hopper-medium" and float(rows[0]["paper"]) == 66.2
    assert float(rows[0]["final_minus_paper"]) == pytest.approx(float(rows[0]["final_mean"]) - 66.2)
    assert "66.2 (T1)" in (tmp_path / "runs" / "report" / "report.md").read_text()


def test_auroc_by_hand() -> None:
    scores = np.array([0.9, 0.4, 0.6, 0.4, 0.1])
    positive = np.array([True, True, False, False, False])
    # pairs (pos, neg): 0.9 beats all 3; 0.4 beats 0.1, ties 0.4 (half), loses to 0.6
    assert auroc(scores, positive) == pytest.approx((3 + 1.5) / 6)


def test_run_result_keeps_result_json_layout(tmp_path: Path) -> None:
    entry = SeedResult(
        Point(12.5, 40.0, step=100, success=0.5),
        Point(20.0, 60.0, step=50),
        Point(15.0, 45.0, evaluations=3),
    )
    result = RunResult("bc", "d.hdf5", "Hopper-v5", [3], {3: entry}, score_mean=40.0, score_std=0.0)
    data = result.to_dict()
    assert data["per_seed"]["3"] == {
        "final": {"step": 100, "return": 12.5, "score": 40.0, "success": 0.5},
        "best": {"step": 50, "return": 20.0, "score": 60.0},
        "last3": {"evaluations": 3, "return": 15.0, "score": 45.0},
    }
    assert "updates" not in data and "evaluated_with" not in data  # unset fields stay out
    path = tmp_path / "result.json"
    path.write_text(json.dumps(data))
    assert RunResult.read(path) == result
    path.write_text('{"algo": "bc"')  # cut short
    with pytest.raises(VacoError, match="result.json: not a readable result.json"):
        RunResult.read(path)


def test_tier_shares_and_weight_by_step_by_hand() -> None:
    from vaco.analysis.scoring import tier_shares, weight_by_step

    weight = np.array([1.0, 3.0, 2.0, 2.0, 2.0])
    tier = np.array(["medium", "medium", "expert", "expert", "expert"])
    step = np.array([0, 60, 0, 60, 120])
    shares = tier_shares(weight, tier)
    assert shares["medium"] == {"weight": 0.4, "rows": 0.4}
    by_step = weight_by_step(weight, step, tier)
    assert (by_step[0]["from"], by_step[0]["to"], by_step[-1]["to"]) == (0, 50, None)
    assert by_step[1]["medium"] == {"rows": 1, "mean_weight": 3.0}
    assert by_step[2]["medium"] == {"rows": 0, "mean_weight": None}
    assert weight_by_step(weight, step, None)[0]["all"] == {"rows": 2, "mean_weight": 1.5}


def test_within_episode_pearson_effective_share_and_iql_weights_by_hand() -> None:
    from vaco.analysis.scoring import (
        effective_share,
        iql_weights,
        top_share,
        within_episode_pearson,
    )

    episode = np.array([0, 0, 0, 1, 1, 1])
    x = np.array([1.0, 2, 3, 10, 11, 12])
    # across episodes y falls as x rises; inside each it rises with x
    y = np.array([5.0, 6, 7, 0, 1, 2])
    assert np.corrcoef(x, y)[0, 1] < 0
    assert within_episode_pearson(x, y, episode) == pytest.approx(1.0)
    # inside the first episode with x, against it in the second: no relation in all
    assert within_episode_pearson(x, np.array([0.0, 1, 2, 5, 4, 3]), episode) == pytest.approx(0)
    assert effective_share(np.ones(4)) == pytest.approx(1.0)
    assert effective_share(np.array([1.0, 0, 0, 0])) == pytest.approx(0.25)
    assert effective_share(np.array([2.0, 1, 1])) == pytest.approx(16 / 18)
    # the heaviest tenth of 20 rows is 2 rows; of 5 rows, still one
    assert top_share(np.ones(20)) == pytest.approx(0.1)
    assert top_share(np.r_[np.full(2, 9.0), np.ones(18)]) == pytest.approx(0.5)
    assert top_share(np.array([1.0, 4, 1, 2, 2])) == pytest.approx(0.4)
    # IQL's defaults: beta 3, clip 100
    assert iql_weights(np.array([0.0, 1, 10])) == pytest.approx([1, np.exp(3), 100], rel=1e-6)


@pytest.mark.xdist_group("sweep_root")
def test_data_score_ranks_episodes_of_known_tiers(sweep_root: Path, tmp_path: Path) -> None:
    from vaco.data import load_dataset, write_hdf5

    # the projectile medium-expert data, reordered into an expert part and a medium part
    data = load_dataset("projectile-medium-expert")
    expert = np.tile([True, True, False, False], data.n_transitions // 4)
    order = np.concatenate([np.flatnonzero(expert), np.flatnonzero(~expert)])
    arrays = {k: getattr(data, k)[order] for k in ("observations", "actions", "rewards")}
    arrays.update(
        {k: getattr(data, k)[order] for k in ("next_observations", "terminals", "timeouts")}
    )
    n = int(expert.sum())
    info = replace(
        data.info, extra={"part_tiers": ["expert", "medium"], "part_transitions": [n, n]}
    )
    tiered = write_hdf5(replace(data, **arrays, info=info), tmp_path / "tiered.hdf5")
    run = sweep_root / "projectile-medium-expert" / "vaco" / "seed0"
    out = tmp_path / "scores"
    assert main(["data", "score", str(run), "--dataset", str(tiered), "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert [int(r["rank"]) for r in rows] == list(range(1, len(rows) + 1))
    weights = np.array([float(r["mean_weight"]) for r in rows])
    assert np.all(np.diff(weights) <= 0)  # ranked best first
    is_expert = np.array([r["tier"] == "expert" for r in rows])
    assert is_expert.sum() == n
    with np.load(out / "weights.npz") as stored:
        assert stored["transition_weight"].shape == (data.n_transitions,)
    # the printed AUROC is the share of (expert, medium) pairs the weights order correctly
    pairs = weights[is_expert][:, None] - weights[~is_expert][None, :]
    brute = float(np.mean(pairs > 0) + 0.5 * np.mean(pairs == 0))
    from vaco.analysis.scoring import score_run

    result = score_run(run, str(tiered))
    assert result["auroc"]["expert vs medium"]["meta_weight"] == pytest.approx(brute, abs=1e-6)
    assert set(yaml.safe_load(json.dumps(result["pearson_return"]))) == {
        "meta_weight",
        "iql_advantage",
    }
    assert set(result["effective_share"]) == {"meta_weight", "iql_weight"}
    assert 0 < result["effective_share"]["meta_weight"] <= 1
    assert 0.1 <= result["top_tenth_share"]["meta_weight"] <= 1
    stored_weights = np.load(out / "weights.npz")["transition_weight"]
    assert result["weight_quantiles"]["0.5"] == pytest.approx(float(np.median(stored_weights)))
    assert list(result["weight_quantiles"].values()) == sorted(result["weight_quantiles"].values())
    # the toy's episodes are single launches: inside an episode there is nothing to order
    assert np.isnan(result["pearson_advantage_within_episode"])


@pytest.mark.xdist_group("sweep_root")
def test_report_of_committed_cells_without_checkpoints(
    sweep_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A grid's committed cells keep no checkpoint (benchmarks/grid.py): the report still
    renders, and says which weight studies it could not recompute."""
    import shutil

    root = tmp_path / "cells"
    shutil.copytree(sweep_root, root, ignore=shutil.ignore_patterns("checkpoint.npz", "report"))
    assert main(["report", str(root), "--out", str(tmp_path / "out")]) == 0
    text = (tmp_path / "out" / "report.md").read_text()
    assert text.count("no checkpoint here") == 2  # the two VACO seeds
    # scoring such a cell's weights says why it cannot, in one line
    capsys.readouterr()
    cell = root / "projectile-medium-expert" / "vaco" / "seed0"
    assert main(["data", "score", str(cell), "--out", str(tmp_path / "scores")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no checkpoint" in err and "--resume" not in err
    assert not (tmp_path / "scores").exists()


@pytest.mark.xdist_group("sweep_root")
def test_report_of_chosen_columns_with_one_borrowed(
    sweep_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--columns keeps labels in the order given; --add DIR:LABEL borrows a column that
    another grid ran; a label in both, or one that no run has, is refused before writing."""
    import shutil

    skip = shutil.ignore_patterns("checkpoint.npz", "report")
    grid, other = tmp_path / "grid", tmp_path / "other"
    shutil.copytree(sweep_root, grid, ignore=skip)
    shutil.copytree(sweep_root / "projectile-medium-expert" / "bc-awr", other / "ds" / "bc-awr")
    shutil.rmtree(grid / "projectile-medium-expert" / "bc-awr")
    out = tmp_path / "out"
    args = ["report", str(grid), "--out", str(out), "--no-studies"]
    assert main([*args, "--columns", "vaco-no-q,bc-awr,vaco", "--add", f"{other}:bc-awr"]) == 0
    text = (out / "report.md").read_text()
    header = next(line for line in text.splitlines() if line.startswith("| dataset |"))
    assert header.split("|")[2:5] == [" vaco-no-q ", " bc-awr ", " vaco "]
    assert "- bc-awr: `bc-awr`; borrowed from `other/`" in text
    assert "Columns borrowed from other run directories: bc-awr (`other/`)" in text
    assert "| projectile-medium-expert | vaco-no-q - bc-awr |" in text
    assert main([*args, "--columns", "vaco,vaco-no-q"]) == 0
    text = (out / "report.md").read_text()
    header = next(line for line in text.splitlines() if line.startswith("| dataset |"))
    assert header.split("|")[2:4] == [" vaco ", " vaco-no-q "] and "- bc-awr:" not in text
    capsys.readouterr()
    refused = tmp_path / "refused"
    for extra, message in (
        (["--columns", "vaco,nope"], "no runs labelled 'nope'"),
        (["--add", f"{grid}:vaco"], "is both under"),
        (["--add", str(other)], "expected DIR:LABEL"),
    ):
        assert main(["report", str(grid), "--out", str(refused), *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err
    assert not refused.exists()


def test_evaluation_noise_by_hand(tmp_path: Path) -> None:
    from vaco.analysis.report import Group, evaluation_noise

    run = tmp_path / "run"
    run.mkdir()
    evals = [(10, 40.0, 20.0), (20, 60.0, 40.0), (30, 50.0, 60.0), (40, 80.0, 0.0)]
    (run / "metrics.jsonl").write_text(
        "".join(
            json.dumps({"step": s, "seed": 0, "eval/score": sc, "eval/return_std": sd}) + "\n"
            for s, sc, sd in evals
        )
    )
    group = Group("d", "bc", "bc", runs=[run], budget={"eval_episodes": 4})
    group.references.append([0.0, 200.0])
    row = evaluation_noise({("d", "bc"): group})[-1]
    # s.e. in score points: return std * (100 / 200) / sqrt(4), median of the periodic ones
    within = np.median([sd * 0.5 / 2 for _, _, sd in evals[:-1]])
    assert row == f"| d | bc | {within:.1f} | {np.std([60.0, 50.0, 80.0]):.1f} |"


def test_decided_pairs_average_row_by_hand() -> None:
    from vaco.analysis.report import Group, decided_pairs

    finals = {
        ("Hopper-v5-medium-expert", "bc"): [80.0, 90.0, 100.0],
        ("Hopper-v5-medium-expert", "iql"): [60.0, 70.0],
        ("Hopper-v5-medium-replay", "bc"): [20.0, 24.0],
        ("Hopper-v5-medium-replay", "iql"): [30.0, 31.0, 35.0],
    }
    # last-3 means that reverse the medium-expert order: a budget where IQL still climbs
    last3s = {
        ("Hopper-v5-medium-expert", "bc"): [85.0, 95.0, 90.0],
        ("Hopper-v5-medium-expert", "iql"): [100.0, 104.0],
        ("Hopper-v5-medium-replay", "bc"): [21.0, 23.0],
        ("Hopper-v5-medium-replay", "iql"): [29.0, 33.0, 31.0],
    }
    groups = {
        key: Group(key[0], key[1], key[1], finals=vals, last3s=last3s[key])
        for key, vals in finals.items()
    }
    lines = decided_pairs(groups)

    def by_hand(values: dict[tuple[str, str], list[float]]) -> str:
        se = [
            np.sqrt(
                np.var(values[(d, "bc")], ddof=1) / len(values[(d, "bc")])
                + np.var(values[(d, "iql")], ddof=1) / len(values[(d, "iql")])
            )
            for d in ("Hopper-v5-medium-expert", "Hopper-v5-medium-replay")
        ]
        diff = np.mean(
            [
                np.mean(values[(d, "bc")]) - np.mean(values[(d, "iql")])
                for d in ("Hopper-v5-medium-expert", "Hopper-v5-medium-replay")
            ]
        )
        two_se = 2 * np.sqrt(se[0] ** 2 + se[1] ** 2) / 2
        return f"{diff:+.1f} | {two_se:.1f} | {'yes' if abs(diff) > two_se else 'no'}"

    assert (
        lines[-1] == f"| **average** (Table 1) | bc - iql | {by_hand(finals)} | {by_hand(last3s)} |"
    )
    expert = next(line for line in lines if line.startswith("| Hopper-v5-medium-expert |"))
    # decided on both measures, in opposite directions
    assert "| bc - iql | +25.0 |" in expert and "| yes | -12.0 |" in expert
    assert expert.endswith("| yes |")
    # runs that record no last-3 mean: the final's cells alone
    groups[("Hopper-v5-medium-replay", "iql")].last3s = []
    assert decided_pairs(groups)[-1].endswith(f"| {by_hand(finals)} | - | | |")
    # one seed on one dataset: no standard error there, so no average row
    groups[("Hopper-v5-medium-replay", "bc")] = Group(
        "Hopper-v5-medium-replay", "bc", "bc", finals=[20.0]
    )
    assert not any(line.startswith("| **average**") for line in decided_pairs(groups))


def test_the_report_names_simulator_versions_that_differ() -> None:
    from vaco.analysis.report import Group, simulator_lines

    same, other = Group("hopper-medium", "bc", "bc"), Group("hopper-medium", "iql", "iql")
    assert simulator_lines({("hopper-medium", "bc"): same}) == []
    other.simulators.add(("mujoco", "3.11.0", "3.17.0"))
    lines = simulator_lines({("hopper-medium", "bc"): same, ("hopper-medium", "iql"): other})
    assert lines == ["- hopper-medium: recorded with mujoco 3.11.0, evaluated with mujoco 3.17.0"]


def test_weight_studies_pass_over_pixel_runs(tmp_path: Path) -> None:
    """A pixel VACO run's weights read encoded frames, which the studies do not score: the
    report says so instead of stopping."""
    from vaco.analysis.report import Group, weight_studies

    name = "datasets_vd4rl_walker_walk_medium_expert_84px"
    group = Group(name, "vaco", "vaco", pixels=True, runs=[tmp_path / "seed0"])
    lines = weight_studies({(name, "vaco"): group}, tmp_path)
    assert lines[-1] == f"| {name}/vaco | seed0 | not studied on pixels | | | | |"


def test_average_without_expert_only_where_the_table_has_expert_data() -> None:
    from vaco.analysis.report import _average_rows

    mixed = ["hopper-medium-expert-v2", "hopper-medium-replay-v2"]
    means = {"bc": [("hopper-medium-expert-v2", 90.0), ("hopper-medium-replay-v2", 30.0)]}
    assert _average_rows(mixed, ["bc"], means, 0) == ["| **average** | 60.0 |"]
    with_expert = [*mixed, "hopper-expert-v2"]
    means["bc"].append(("hopper-expert-v2", 111.0))
    assert _average_rows(with_expert, ["bc"], means, 0) == [
        "| **average** | 77.0 |",
        "| **average without expert** | 60.0 |",
    ]

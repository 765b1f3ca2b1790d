"""Tier 2: every algorithm through `vaco train`, the run artifacts, resume after SIGKILL,
failure handling and `vaco eval`."""

from __future__ import annotations

import errno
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
from conftest import TINY, write_d4rl_file

from vaco.algos import ALGORITHMS
from vaco.checkpoint import PROGRESS_KEY, read_progress
from vaco.cli import main
from vaco.errors import VacoError
from vaco.results import RunResult

TINY_SET = [arg for k, v in TINY.items() for arg in (f"--{k.replace('_', '-')}", str(v))]


def _train(out: Path, algo: str, *extra: str, parallel: str = "vmap") -> int:
    return main(
        [
            "train",
            algo,
            "--steps",
            "40",
            "--chunk",
            "20",
            "--seeds",
            "0,1",
            "--eval-episodes",
            "5",
            "--out",
            str(out),
            "--quiet",
            "--parallel",
            parallel,
            *TINY_SET,
            *extra,
        ]
    )


# one name per implementation and phase layout; a preset (vaco-no-q, bc-value, ...) changes
# only its config, whose updates test_algos runs for every name, through the same loop
THROUGH_THE_CLI = ["bc", "td3", "td3bc", "iql", "cql", "bc-awr", "vaco", "vaco-alg2"]


def test_the_cli_runs_cover_every_implementation() -> None:
    assert {ALGORITHMS[a].entry for a in THROUGH_THE_CLI} == {s.entry for s in ALGORITHMS.values()}
    assert {ALGORITHMS[a].preset.get("schedule") for a in THROUGH_THE_CLI} == {None, "joint"}


@pytest.mark.parametrize("algo", THROUGH_THE_CLI)
def test_every_algorithm_trains_through_the_cli(
    tmp_path: Path, algo: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _train(tmp_path / algo, algo, "--no-tensorboard") == 0
    out = capsys.readouterr().out
    assert "normalised score" in out
    result = json.loads((tmp_path / algo / "result.json").read_text())
    assert result["algo"] == algo and set(result["per_seed"]) == {"0", "1"}
    assert np.isfinite(result["score_mean"])


def test_artifacts_exist_and_parse(tmp_path: Path) -> None:
    out = tmp_path / "run"
    # Processes mode (the default on a multi-core CPU) must leave the same layout.
    assert _train(out, "vaco", "--eval-every", "20", parallel="processes") == 0
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["run"]["algo"] == "vaco" and config["algorithm"]["hidden"] == 32
    dataset = json.loads((out / "dataset.json").read_text())
    assert dataset["dataset"]["transitions"] == 2000 and "obs_mean" in dataset["preprocessing"]
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    keys = set().union(*rows)
    assert {
        "train/value_loss",
        "train/weighted_bc_loss",
        "train/outer_q",
        "train/hypergrad_norm",
        "train/weight_std",
        "eval/score",
        "eval/return_mean",
        "train/q_calibration_bias",
        "train/q_calibration_corr",
    } <= keys
    assert all(
        k in ("step", "seed", "phase", "warning") or k.startswith(("train/", "eval/")) for k in keys
    )
    assert (
        sum("eval/score" in r for r in rows) == 2 * 2
    )  # evaluations at steps 60 and 80, two seeds
    assert list((out / "tb" / "seed_0").glob("events.out.tfevents.*"))
    with np.load(out / "checkpoint.npz", allow_pickle=False) as ckpt:
        assert any(k.startswith(".state.meta") for k in ckpt.files)
    result = json.loads((out / "result.json").read_text())
    for key in (
        "per_seed",
        "score_mean",
        "score_std",
        "wall_time_s",
        "updates_per_s_per_seed",
        "commit",
        "machine",
    ):
        assert key in result
    assert (out / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*"))
    # The exported policy runs with NumPy alone and matches the trained policy.
    code = (
        "import sys, numpy as np; from vaco.export import NumpyPolicy;"
        f"p = NumpyPolicy.load({str(out / 'policy_seed0.npz')!r});"
        "a = p(np.array([[1.0], [5.0]], np.float32)); assert a.shape == (2, 1);"
        "assert 'jax' not in sys.modules; print(repr(a.tolist()))"
    )
    printed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    from vaco.checkpoint import load_checkpoint
    from vaco.loop.run import Run, RunConfig

    run = Run(RunConfig.from_dict(config["run"]))
    carry, _ = load_checkpoint(out / "checkpoint.npz", run.initial_carry())
    import jax

    state0 = jax.tree_util.tree_map(lambda x: x[0], carry.state)
    unit = np.asarray(run.algo.act(state0, run.prep.normalize_obs(np.array([[1.0], [5.0]]))))
    assert np.allclose(run.prep.env_actions(unit), np.array(eval(printed)), atol=1e-5)


def test_eval_reproduces_final_evaluation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert _train(out, "iql", "--no-tensorboard") == 0
    capsys.readouterr()
    assert main(["eval", str(out), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    result = json.loads((out / "result.json").read_text())
    assert evaluated["score_mean"] == result["score_mean"]
    for seed, returns in evaluated["episode_returns"].items():
        assert len(returns) == result["eval_episodes"]
        assert np.mean(returns) == pytest.approx(result["per_seed"][seed]["final"]["return"])
    for lengths in evaluated["episode_lengths"].values():
        assert len(lengths) == result["eval_episodes"] and min(lengths) >= 1
    assert "episode_returns" not in result and "episode_lengths" not in result
    assert main(["eval", str(out), "--seed", "1", "--json"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert one["per_seed"]["1"]["final"]["score"] == result["per_seed"]["1"]["final"]["score"]


def test_resume_after_sigkill_matches_uninterrupted(tmp_path: Path) -> None:
    args = [
        "train",
        "vaco",
        "--steps",
        "3000",
        "--chunk",
        "100",
        "--seeds",
        "0",
        "--eval-episodes",
        "5",
        "--quiet",
        "--no-tensorboard",
        *TINY_SET,
    ]
    full, killed = tmp_path / "full", tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-m", "vaco.cli", *args, "--out", str(killed)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    ckpt = killed / "checkpoint.npz"
    deadline = time.time() + 120
    step = 0
    while time.time() < deadline and proc.poll() is None:
        if ckpt.exists():
            step = read_progress(ckpt)["global_step"]
            if step >= 1000:
                break
        time.sleep(0.01)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 1000 <= step < 6000 and not (killed / "result.json").exists()
    assert main(["train", "--resume", str(killed), "--quiet"]) == 0
    assert main([*args, "--out", str(full)]) == 0
    with np.load(full / "checkpoint.npz") as a, np.load(killed / "checkpoint.npz") as b:
        for key in a.files:
            if key != PROGRESS_KEY:
                assert np.array_equal(a[key], b[key]), key
    ra, rb = (json.loads((d / "result.json").read_text()) for d in (full, killed))
    assert ra["per_seed"] == rb["per_seed"]

    def rows(d: Path) -> list[dict[str, object]]:
        return [json.loads(x) for x in (d / "metrics.jsonl").read_text().splitlines()]

    assert rows(full) == rows(killed)


def test_nan_in_data_is_caught_at_load(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import h5py

    path = tmp_path / "data.hdf5"
    write_d4rl_file(path, [5, 5], timeout_eps=set())
    with h5py.File(path, "r+") as f:
        f["rewards"][3] = np.inf
    assert (
        main(
            [
                "train",
                "bc",
                "--dataset",
                str(path),
                "--out",
                str(tmp_path / "r"),
                "--quiet",
            ]
        )
        == 2
    )
    assert "'rewards' contains NaN or inf (first at row 3)" in capsys.readouterr().err
    assert not (tmp_path / "r" / "checkpoint.npz").exists()


def test_diverging_learning_rate_is_caught(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r"
    code = main(
        [
            "train",
            "iql",
            "--steps",
            "200",
            "--chunk",
            "20",
            "--seeds",
            "0",
            "--out",
            str(out),
            "--quiet",
            "--no-tensorboard",
            *TINY_SET,
            "--lr",
            "1e30",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "became NaN/inf at step" in err and "last good checkpoint" in err
    assert not (out / "result.json").exists()


def test_disk_full_is_reported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vaco.checkpoint

    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(vaco.checkpoint.np, "savez", full)
    from vaco.loop.run import RunConfig
    from vaco.loop.train import train

    with pytest.raises(VacoError, match="No space left on device"):
        train(
            RunConfig(
                algo="bc", steps=20, chunk=20, seeds=(0,), options=dict(TINY), tensorboard=False
            ),
            tmp_path / "r",
            progress_bar=False,
        )
    assert not list((tmp_path / "r").glob(".checkpoint*"))


def test_the_result_names_the_commit_training_started_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vaco.loop.train as loop
    from vaco.loop.run import RunConfig

    head = ["started"]  # the checkout's commit, which moves on once a checkpoint is written
    save = loop.save_checkpoint

    def save_then_commit(*args: Any, **kwargs: Any) -> Any:
        head[0] = "moved on"
        return save(*args, **kwargs)

    monkeypatch.setattr(loop, "save_checkpoint", save_then_commit)
    monkeypatch.setattr(loop, "stamp", lambda: {"commit": head[0], "machine": "here"})
    config = RunConfig(
        algo="bc", steps=20, chunk=20, seeds=(0,), options=dict(TINY), tensorboard=False
    )
    result = loop.train(config, tmp_path / "r", progress_bar=False)
    assert head == ["moved on"] and result.commit == "started"
    assert json.loads((tmp_path / "r" / "result.json").read_text())["commit"] == "started"


def test_bad_cli_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "nope", "--out", str(tmp_path / "a"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "vaco-no-q" in err  # tyro lists the algorithms
    cfg = tmp_path / "wrong.yaml"
    cfg.write_text("algo: bc\noptions: {hiden: 16}\n")
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "w")]) == 2
    assert "unknown option 'hiden' for bc" in capsys.readouterr().err
    cfg.write_text("algo: bc\noptions: {hidden: 1.5}\n")
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "w")]) == 2
    assert "hidden=1.5 for bc must be of type int" in capsys.readouterr().err
    assert not (tmp_path / "w").exists()
    assert main(["train", "--resume", str(tmp_path / "missing"), "--quiet"]) == 2
    assert "no run to resume" in capsys.readouterr().err
    cfg = tmp_path / "c.yaml"
    cfg.write_text("algo: bc\nsteps: [1, 2\n")
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "b")]) == 2
    assert "not valid YAML" in capsys.readouterr().err
    assert main(["train", "vaco-no-q", "--help"]) == 0  # the algorithm's own fields
    shown = capsys.readouterr().out
    assert "--meta-adam-eps" in shown and "Adam epsilon of the meta network" in shown
    assert "--no-meta-use-q" in shown and "--dataset" in shown


def test_out_of_range_and_contradicting_flags_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["train", "--steps", "-5", "--out", str(tmp_path / "neg"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "vaco: error: steps must be at least 1 (got -5)"
    assert not (tmp_path / "neg").exists()
    out = tmp_path / "r"
    assert _train(out, "bc", "--no-tensorboard") == 0
    capsys.readouterr()
    assert main(["train", "--resume", str(out), "--steps", "80", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "steps=80 (stored 40)" in err and "new --out" in err
    assert main(["train", "--resume", str(out), "--hidden", "64", "--quiet"]) == 2
    assert "options=" in capsys.readouterr().err
    # flags that agree with the stored run are fine
    assert main(["train", "--resume", str(out), "--steps", "40", "--quiet"]) == 0


def test_eval_reuses_the_stored_preprocessing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """TD3+BC standardises states with the dataset's statistics. After training, the data
    file changes; a refit would give other statistics, the stored ones give the same score."""
    from dataclasses import replace

    from vaco.data import projectile_dataset, write_hdf5

    data = projectile_dataset()
    path = write_hdf5(data, tmp_path / "projectile.hdf5")
    out = tmp_path / "r"
    assert _train(out, "td3bc", "--dataset", str(path), "--no-tensorboard") == 0
    capsys.readouterr()
    write_hdf5(replace(data, observations=data.observations * 3 + 1), path)
    assert main(["eval", str(out), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    result = json.loads((out / "result.json").read_text())
    once = {"evaluations": 1}  # vaco eval evaluates once: its last-three mean is that one
    assert evaluated["per_seed"] == {
        s: {
            "final": {**e["final"], "step": -1},
            "best": {**e["final"], "step": -1},
            "last3": {**once, "return": e["final"]["return"], "score": e["final"]["score"]},
        }
        for s, e in result["per_seed"].items()
    }


def test_yaml_config_supplies_settings(tmp_path: Path) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        yaml.safe_dump(
            {
                "algo": "bc",
                "steps": 20,
                "chunk": 20,
                "seeds": [3],
                "eval_episodes": 4,
                "options": dict(TINY),
            }
        )
    )
    assert (
        main(
            [
                "train",
                "--config",
                str(cfg),
                "--out",
                str(tmp_path / "r"),
                "--quiet",
                "--no-tensorboard",
            ]
        )
        == 0
    )
    result = json.loads((tmp_path / "r" / "result.json").read_text())
    assert result["seeds"] == [3] and result["algo"] == "bc"


def test_processes_mode_matches_vmap(tmp_path: Path) -> None:
    common = [
        "train",
        "iql",
        "--steps",
        "60",
        "--chunk",
        "30",
        "--seeds",
        "0,1,2",
        "--eval-episodes",
        "5",
        "--quiet",
        "--no-tensorboard",
        *TINY_SET,
    ]
    assert main([*common, "--parallel", "processes", "--out", str(tmp_path / "p")]) == 0
    assert main([*common, "--parallel", "vmap", "--out", str(tmp_path / "v")]) == 0
    rp, rv = (json.loads((tmp_path / d / "result.json").read_text()) for d in ("p", "v"))
    for seed in ("0", "1", "2"):
        assert rp["per_seed"][seed]["final"]["return"] == pytest.approx(
            rv["per_seed"][seed]["final"]["return"], rel=1e-5
        )
    rows = [json.loads(x) for x in (tmp_path / "p" / "metrics.jsonl").read_text().splitlines()]
    assert {r["seed"] for r in rows} == {0, 1, 2} and len(rows) == len(
        (tmp_path / "v" / "metrics.jsonl").read_text().splitlines()
    )
    assert main(["eval", str(tmp_path / "p"), "--json"]) == 0


def test_collapsing_meta_weights_warn(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # an unbounded output with a large meta learning rate collapses within a few chunks, on
    # the paper's signal (with the toy's default action term, larger, this run went on to
    # NaN at step 683 and stopped with the run's NaN error instead)
    out = tmp_path / "collapse"
    args = ["--dataset", "projectile-medium-expert", "--no-tensorboard"]
    args += ["--meta-output", "softplus", "--meta-lr", "1e-2", "--action-term", "0"]
    assert (
        main(
            ["train", "vaco", "--steps", "400", "--chunk", "100", "--seeds", "0"]
            + ["--out", str(out), "--quiet", "--parallel", "vmap", *TINY_SET, *args]
        )
        == 0
    )
    assert "meta weights collapsed" in capsys.readouterr().err
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    warnings = [r for r in rows if "warning" in r]
    assert len(warnings) == 1 and "meta_output" in warnings[0]["warning"]


def test_auto_hypergradient_is_measured_recorded_and_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from vaco.loop.run import RunDir, stored_config
    from vaco.loop.tuning import FORMS

    out = tmp_path / "auto"
    assert _train(out, "vaco", "--no-tensorboard", "--hypergradient", "auto") == 0
    assert "hypergradient=auto chose" in capsys.readouterr().err
    stored = yaml.safe_load((out / "config.yaml").read_text())
    tuning = stored["tuning"]["hypergradient"]
    chosen = tuning["chose"]
    assert chosen in FORMS and tuning["asked"] == "auto"
    assert all(tuning["updates_per_s_per_seed"][f] > 0 for f in FORMS)
    speeds = tuning["updates_per_s_per_seed"]
    assert speeds[chosen] == max(speeds.values())
    # The choice replaces "auto" in the stored options (a resume and workers keep it) ...
    assert stored["run"]["options"]["hypergradient"] == chosen
    assert stored["algorithm"]["hypergradient"] == chosen
    assert stored_config(RunDir(out)).options["hypergradient"] == chosen
    # ... and goes into the metrics log and the result.
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in rows if "tuning" in r] == [0, 1]
    assert (
        json.loads((out / "result.json").read_text())["tuning"]["hypergradient"]["chose"] == chosen
    )


def test_help_and_bad_flags_do_not_load_jax() -> None:
    """`vaco --help`, `vaco train --help` and a mistyped flag answer without importing the
    numerical stack (it took 11 s on a slow pass of this machine)."""
    for argv in (["--help"], ["train", "--help"], ["train", "--no-such-flag"]):
        code = (
            "import sys\nfrom vaco.cli import main\ntry:\n"
            f"    main({argv!r})\nexcept SystemExit:\n    pass\n"
            "loaded = sorted(m for m in sys.modules if m.split('.')[0] in ('jax', 'flax'))\n"
            "assert not loaded, loaded"
        )
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-500:]


def test_compare_trains_each_algorithm_once_and_prints_the_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["compare", "--algos", "bc", "--steps", "20", "--chunk", "20", "--seeds", "0"]
    args += ["--eval-episodes", "2", "--parallel", "vmap", "--out", str(tmp_path), "--quiet"]
    assert main(args) == 0
    first = capsys.readouterr().out
    assert "training bc (1 seeds)" in first and "2 evaluation episodes per seed" in first
    stored = RunResult.read(tmp_path / "bc" / "result.json")
    assert stored.updates == 20 and stored.seeds == [0]
    assert main(args) == 0  # finished: read back, not trained again
    again = capsys.readouterr().out
    assert "training bc" not in again
    assert again.splitlines()[-2] == first.splitlines()[-2]  # the same table row

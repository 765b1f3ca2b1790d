"""Tier 1: the run layer's pieces without training: config checks, seed spreading, random
streams, atomic writes, progress round trips."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vaco.errors import VacoError
from vaco.evaluate import EvalRecord
from vaco.io import atomic_write, write_json
from vaco.loop.parallel import UNPINNED, assign, slot_cores
from vaco.loop.run import Progress, RunConfig
from vaco.seeding import Stream, generator, reset_seed


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"steps": -5}, "steps must be at least 1"),
        ({"chunk": 0}, "chunk must be at least 1"),
        ({"eval_episodes": 0}, "eval_episodes must be at least 1"),
        ({"eval_every": -1}, "eval_every must be 0"),
        ({"seeds": ()}, "no seeds given"),
        ({"seeds": (1, 1)}, "distinct"),
        ({"ref_min": 0.0}, "give both --ref-min and --ref-max"),
        ({"parallel": "threads"}, "unknown parallel mode"),
    ],
)
def test_run_config_refuses_out_of_range_values(settings: dict[str, object], message: str) -> None:
    with pytest.raises(VacoError, match=message):
        RunConfig(**settings)  # type: ignore[arg-type]


def test_algorithm_literals_are_checked_when_built() -> None:
    from vaco.algos import make_config

    with pytest.raises(VacoError, match="unknown hypergradient 'fast'; use autodiff, closed-form"):
        make_config("vaco", {"hypergradient": "fast"})
    with pytest.raises(VacoError, match="unknown reward_mode"):
        make_config("iql", {"reward_mode": "scaled"})
    with pytest.raises(VacoError, match="batch_size must be at least 1"):
        make_config("bc", {"batch_size": 0})


def test_seeds_spread_so_no_core_idles() -> None:
    # as many pinned groups as cores when the seeds divide evenly
    assert assign([0, 1, 2, 3], [0, 1]) == [([0, 2], 0), ([1, 3], 1)]
    # otherwise one process per seed, left to the scheduler: 3 seeds on 2 cores is not 2 + 1,
    # and one seed is not pinned to core 0, where a second run beside it would be too
    assert assign([0, 1, 2], [0, 1]) == [([0], UNPINNED), ([1], UNPINNED), ([2], UNPINNED)]
    assert assign([5], [0, 1]) == [([5], UNPINNED)]
    # a sweep's workers: pinned one to each core only when they fill the machine
    assert slot_cores(2, [0, 1]) == [0, 1]
    assert slot_cores(1, [0, 1]) == [UNPINNED]
    assert slot_cores(3, [0, 1]) == [UNPINNED] * 3


def test_random_streams_never_meet() -> None:
    # the old arithmetic gave (seed 0, episode 1000) and (seed 1, episode 0) one reset seed
    assert reset_seed(Stream.EVAL_RESET, 0, 1000) != reset_seed(Stream.EVAL_RESET, 1, 0)
    assert reset_seed(Stream.RECORD_RESET, 0, 10_000) != reset_seed(Stream.RECORD_RESET, 1, 0)
    seeds = {reset_seed(s, seed, k) for s in Stream for seed in range(3) for k in range(2000)}
    assert len(seeds) == len(Stream) * 3 * 2000
    assert reset_seed(Stream.SAC_RESET, 4, 7) == reset_seed(Stream.SAC_RESET, 4, 7)
    a, b = generator(Stream.ACTION_NOISE, 0, 1), generator(Stream.ACTION_NOISE, 1, 0)
    assert a.uniform() != b.uniform()


def test_atomic_write_leaves_nothing_on_failure(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    write_json(target, {"a": 1})

    def fail(tmp: Path) -> None:
        tmp.write_text("half")
        raise OSError(28, os.strerror(28))

    with pytest.raises(VacoError, match="No space left on device"):
        atomic_write(target, fail)
    assert json.loads(target.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
    mask = os.umask(0o022)
    try:
        write_json(target, {"b": 2})
    finally:
        os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o644  # not mkstemp's 0600


def test_progress_round_trips_through_json() -> None:
    evals = [EvalRecord(60, [[1.0]]), EvalRecord(80, [[2.0]], [[1.0]])]
    p = Progress(phase=1, phase_step=20, global_step=60, evals=evals)
    stored = json.loads(json.dumps(p.to_dict()))
    assert "success" not in stored["evals"][0]  # the checkpoint's JSON keeps its old layout
    assert Progress.from_dict(stored) == p


def test_minari_download_fails_clearly_offline(tmp_path: Path) -> None:
    env = {
        **os.environ,
        "HF_HUB_OFFLINE": "1",
        "MINARI_DATASETS_PATH": str(tmp_path / "minari"),
    }
    proc = subprocess.run(
        [sys.executable, "-m", "vaco.cli", "data", "info", "mujoco/hopper/medium-v0"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "could not load Minari dataset" in lines[0] and "network" in lines[0]
    assert "not installed" not in lines[0]

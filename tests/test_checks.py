"""Dataset checks and the run diagnostics built on them (Monte-Carlo returns, ESS warning)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import write_d4rl_file

from vaco.data import load_dataset
from vaco.data.checks import discounted_returns, row_tiers, sanity_report
from vaco.loop.diagnostics import ESS_PATIENCE, ESSWatch


def test_discounted_returns_by_hand() -> None:
    rewards = np.array([1.0, 2.0, 3.0, 4.0, 5.0], np.float32)
    starts = np.array([0, 3])
    terminals = np.array([0, 0, 1, 0, 0], np.float32)  # episode 1 terminates, episode 2 is cut
    g = discounted_returns(rewards, starts, 0.5, terminals)
    assert np.allclose(g[:3], [1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3, 3])
    tail = 4.5 / (1 - 0.5)  # the cut episode's mean reward, continued forever
    assert np.allclose(g[3:], [4 + 0.5 * (5 + 0.5 * tail), 5 + 0.5 * tail])


def test_sanity_report_passes_real_layout_and_catches_overwritten_rows(tmp_path: Path) -> None:
    path = tmp_path / "d.hdf5"
    write_d4rl_file(path, [30, 40, 30], timeout_eps={1}, next_obs=True)
    data = load_dataset(str(path))
    data = data.replace(actions=np.tanh(data.observations[:, :2] / 100).astype(np.float32))
    good = sanity_report(data)
    assert good["next_obs_continuity"] == 1.0 and good["ok"], good
    # the generator bug from FINDINGS.md: every row of an episode equals its last observation
    broken = data.replace(observations=np.repeat(data.observations[[29, 69, 99]], [30, 40, 30], 0))
    bad = sanity_report(broken)
    assert not bad["ok"]
    assert bad["next_obs_continuity"] < 0.1 and bad["distinct_obs_fraction"] < 0.1


def test_row_tiers_from_part_metadata(tmp_path: Path) -> None:
    path = tmp_path / "d.hdf5"
    write_d4rl_file(path, [4, 3, 5], timeout_eps=set(), next_obs=True)
    data = load_dataset(str(path))
    assert row_tiers(data) is None
    info = dataclasses.replace(
        data.info,
        tier="medium-expert",
        extra={"part_tiers": ["medium", "expert"], "part_transitions": [5, 7]},
    )
    tiers = row_tiers(data.replace(info=info))
    assert tiers is not None and list(tiers) == ["medium"] * 5 + ["expert"] * 7


def test_row_tiers_of_the_interleaved_projectile_mixture() -> None:
    from vaco.data import load_dataset

    data = load_dataset("projectile-medium-expert")
    tiers = row_tiers(data)
    assert tiers is not None and len(tiers) == data.n_transitions
    assert list(tiers[:8]) == ["expert", "expert", "medium", "medium"] * 2
    # the expert rows are the better launches
    assert data.rewards[tiers == "expert"].mean() > data.rewards[tiers == "medium"].mean()


def test_ess_watch_warns_once_after_patience() -> None:
    watch = ESSWatch(2)
    messages = []
    for _ in range(ESS_PATIENCE + 3):
        messages += watch.update(np.array([0.03, 0.5]))
    assert len(messages) == 1 and messages[0][0] == 0
    assert "meta_output" in messages[0][1]


def test_data_info_check_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from vaco.cli import main

    path = tmp_path / "d.hdf5"
    write_d4rl_file(path, [30, 40], timeout_eps=set(), next_obs=True)
    assert main(["data", "info", str(path), "--check", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["check_next_obs_continuity"] == 1.0
    assert summary["check_distinct_obs_fraction"] == 1.0

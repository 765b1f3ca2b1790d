"""The locomotion grid runner: cells run, are recorded, and a second start skips them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from benchmarks import locomotion


def test_grid_records_cells_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [
        "--datasets",
        "projectile",
        "--algos",
        "bc,bc:wide=hidden=48",
        "--seeds",
        "0",
        "--steps",
        "40",
        "--eval-every",
        "20",
        "--eval-episodes",
        "5",
        "--set",
        "hidden=32",
        "--set",
        "batch_size=64",
        "--out",
        str(tmp_path / "runs"),
        "--results",
        str(tmp_path / "results"),
    ]
    locomotion.main(args)
    cells = sorted((tmp_path / "results" / "projectile").glob("*.json"))
    assert [c.name for c in cells] == ["bc-seed0.json", "bc-wide-seed0.json"]
    wide = json.loads(cells[1].read_text())
    assert wide["options"] == {"batch_size": "64", "hidden": "48"}
    assert [e["step"] for e in wide["evals"]] == [40]  # evaluations fall on chunk ends
    table = (tmp_path / "results" / "table.md").read_text()
    assert "| projectile |" in table and "n=1" in table
    capsys.readouterr()
    locomotion.main(args)
    assert "2 of 2 cells done; running 0" in capsys.readouterr().out
    # a grid stopped after a cell trained but before it was recorded records it, not retrains
    cells[1].unlink()
    locomotion.main(args)
    assert "2 of 2 cells done; running 0" in capsys.readouterr().out
    assert json.loads(cells[1].read_text())["final_score"] == wide["final_score"]

"""Tier 2: the numbers of nine tiny projectile runs against those stored before the run-layer
refactor (tests/data/reference_runs.json, written at the commit it names). Every algorithm
family, both hypergradients and both parallel modes must still give the same losses,
diagnostics and evaluations for the same seeds."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vaco.loop.logs import read_metrics
from vaco.loop.run import RunConfig
from vaco.loop.train import train

PAPER_SIGNAL = {algo: {"action_term": 0.0} for algo in ("vaco", "vaco-alg2", "vaco-paper")}
REFERENCE = json.loads((Path(__file__).parent / "data" / "reference_runs.json").read_text())


def run_numbers(tmp: Path, algo: str, parallel: str, options: dict[str, str]) -> dict[str, float]:
    config = RunConfig(
        algo=algo,
        dataset="projectile",
        seeds=(0, 1),
        steps=100,
        chunk=50,
        eval_episodes=5,
        # stored on the paper's signal, before the toy's domain default action_term=1
        options={"hidden": 32, "batch_size": 64, **PAPER_SIGNAL.get(algo, {}), **options},
        tensorboard=False,
        parallel=parallel,  # type: ignore[arg-type]
    )
    train(config, tmp / "run", progress_bar=False)
    rows = [r for r in read_metrics(tmp / "run" / "metrics.jsonl") if "warning" not in r]
    return {
        f"{r['step']}/{r['seed']}/{k}": v
        for r in rows
        for k, v in r.items()
        if "/" in k and v is not None
    }


@pytest.mark.parametrize(
    "case", REFERENCE["runs"], ids=lambda c: f"{c['algo']}-{c['parallel']}-{len(c['options'])}"
)
def test_numbers_match_the_stored_reference(tmp_path: Path, case: dict[str, object]) -> None:
    got = run_numbers(tmp_path, case["algo"], case["parallel"], case["options"])  # type: ignore[arg-type]
    want: dict[str, float] = case["metrics"]  # type: ignore[assignment]
    assert set(got) == set(want)
    for key, value in want.items():
        assert got[key] == pytest.approx(value, rel=1e-5, abs=1e-6), key

"""What every benchmark shares: where results go and how they are stamped."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vaco.train import commit_id, machine_id

RESULTS = Path(__file__).resolve().parent / "results"


def write_result(stem: str, report: dict[str, Any]) -> Path:
    """Write ``report`` to benchmarks/results/STEM.json, stamped with commit and machine."""
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{stem}.json"
    path.write_text(
        json.dumps({"commit": commit_id(), "machine": machine_id(), **report}, indent=2) + "\n"
    )
    print(f"wrote {path}")
    return path

"""What every benchmark shares: where results go and how they are stamped."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vaco.io import write_json
from vaco.provenance import stamp

RESULTS = Path(__file__).resolve().parent / "results"


def write_result(stem: str, report: dict[str, Any], out: str | None = None) -> Path:
    """Write ``report`` to benchmarks/results/STEM.json (or to ``out``), stamped with commit
    and machine."""
    path = write_json(Path(out) if out else RESULTS / f"{stem}.json", {**stamp(), **report})
    print(f"wrote {path}")
    return path

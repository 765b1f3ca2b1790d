"""Several runs as one job: `compare` trains algorithms side by side on one dataset.

Each run lives in its own directory under ``out``; a finished run is read back instead of
retrained, and an interrupted one resumes from its checkpoint, so a stopped comparison can
be started again.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vaco.run import RunConfig, RunDir
from vaco.train import train


def run_or_resume(
    config: RunConfig, out: Path, progress_bar: bool = True
) -> tuple[dict[str, Any], bool]:
    """The result of ``config`` in ``out``: read back if finished, else trained (resumed if a
    checkpoint exists); and whether it was trained now."""
    run_dir = RunDir(out)
    if run_dir.result.exists():
        return json.loads(run_dir.result.read_text(encoding="utf-8")), False
    resume = run_dir.config.exists() and (
        run_dir.checkpoint.exists() or any(out.glob("workers/g*/checkpoint.npz"))
    )
    if run_dir.config.exists() and not resume:
        # stopped before its first checkpoint: nothing to keep
        for name in (run_dir.config, run_dir.dataset, run_dir.metrics):
            name.unlink(missing_ok=True)
    return train(config, out, resume=resume, progress_bar=progress_bar), True


def compare(
    algos: list[str],
    base: RunConfig,
    out: str | Path,
    progress_bar: bool = True,
    log: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Train every algorithm in ``algos`` with ``base``'s dataset, seeds and budget, into
    ``out/ALGO``; returns their results in order."""
    results = []
    for algo in algos:
        config = RunConfig.from_dict({**base.to_dict(), "algo": algo})
        if log is not None and not RunDir(Path(out) / algo).result.exists():
            log(f"training {algo} ({len(config.seeds)} seeds)...")
        result, _ = run_or_resume(config, Path(out) / algo, progress_bar)
        results.append(result)
    return results

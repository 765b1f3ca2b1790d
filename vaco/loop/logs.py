"""Run metrics: JSONL rows and TensorBoard scalars, keys prefixed ``train/`` and ``eval/``.

Rows are appended and flushed at checkpoints; `RunLogger.offset` is the byte length of
``metrics.jsonl`` at the last flush, so a resumed run truncates what a killed run wrote
after its last checkpoint and the file matches an uninterrupted run's.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from vaco.io import io_error


class RunLogger:
    def __init__(
        self,
        out: Path,
        seeds: list[int],
        offset: int | None = None,
        tensorboard_dir: Path | None = None,
    ) -> None:
        self.path = out / "metrics.jsonl"
        try:
            if offset is not None and self.path.exists():
                with self.path.open("r+b") as f:
                    f.truncate(offset)
            self.file = self.path.open("a", encoding="utf-8")
        except OSError as exc:
            raise io_error(self.path, exc) from exc
        self.seeds = seeds
        self.writers: dict[int, Any] = {}
        if tensorboard_dir is not None:
            from tensorboardX import SummaryWriter

            self.writers = {s: SummaryWriter(str(tensorboard_dir / f"seed_{s}")) for s in seeds}

    def log(self, step: int, seed: int, values: dict[str, float], phase: str | None = None) -> None:
        row: dict[str, Any] = {"step": step, "seed": seed}
        if phase is not None:
            row["phase"] = phase
        row.update({k: (v if math.isfinite(v) else None) for k, v in values.items()})
        try:
            self.file.write(json.dumps(row) + "\n")
        except OSError as exc:
            raise io_error(self.path, exc) from exc
        writer = self.writers.get(seed)
        if writer is not None:
            for key, value in values.items():
                writer.add_scalar(key, value, step)

    def warn(self, step: int, seed: int, message: str) -> None:
        """A ``warning`` row (no metrics) in metrics.jsonl."""
        self.record(step, seed, {"warning": message})

    def record(self, step: int, seed: int, entry: dict[str, Any]) -> None:
        """A row of ``entry`` (no metrics) in metrics.jsonl: a warning, a tuning choice."""
        try:
            self.file.write(json.dumps({"step": step, "seed": seed, **entry}) + "\n")
        except OSError as exc:
            raise io_error(self.path, exc) from exc

    def flush(self) -> int:
        try:
            self.file.flush()
        except OSError as exc:
            raise io_error(self.path, exc) from exc
        for writer in self.writers.values():
            writer.flush()
        return self.path.stat().st_size

    def close(self) -> None:
        self.file.close()
        for writer in self.writers.values():
            writer.close()


def read_metrics(path: Path) -> list[dict[str, Any]]:
    with path.open(encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]

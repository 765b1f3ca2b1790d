"""The schema of a run's ``result.json``: `RunResult`, with a `SeedResult` per seed, each
holding its final, best and last-evaluations `Point`. Training writes it, and the command
line, sweeps, reports and benchmarks read it back with `RunResult.read`, never by key.
No JAX here, so the readers stay light."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vaco.errors import VacoError


@dataclass(frozen=True)
class Point:
    """One seed's evaluation: at a step (final, best), or averaged over its last
    ``evaluations`` (last3)."""

    ret: float
    """Mean return over the episodes (``return`` in the file)."""
    score: float | None = None
    """D4RL-style normalised score, where the run has reference scores."""
    step: int | None = None
    evaluations: int | None = None
    success: float | None = None
    """The domain's success metric (success rate, or tasks completed), where it has one."""

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {}
        if self.step is not None:
            data["step"] = self.step
        if self.evaluations is not None:
            data["evaluations"] = self.evaluations
        data["return"] = self.ret
        for key in ("score", "success"):
            if getattr(self, key) is not None:
                data[key] = getattr(self, key)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Point:
        return cls(
            float(data["return"]),
            data.get("score"),
            data.get("step"),
            data.get("evaluations"),
            data.get("success"),
        )


@dataclass(frozen=True)
class SeedResult:
    final: Point
    """The last evaluation, the one a run is scored by."""
    best: Point
    """The evaluation with the highest mean return."""
    last3: Point | None = None
    """The mean of the last three evaluations (fewer where the run made fewer)."""

    def to_dict(self) -> dict[str, Any]:
        data = {"final": self.final.to_dict(), "best": self.best.to_dict()}
        if self.last3 is not None:
            data["last3"] = self.last3.to_dict()
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SeedResult:
        last3 = data.get("last3")
        return cls(
            Point.from_dict(data["final"]),
            Point.from_dict(data["best"]),
            None if last3 is None else Point.from_dict(last3),
        )


@dataclass(frozen=True)
class RunResult:
    """A finished run (or a re-evaluation of one, which leaves the training fields unset).
    Means and standard deviations are over seeds (ddof 0)."""

    algo: str
    dataset: str
    env_id: str | None
    seeds: list[int]
    per_seed: dict[int, SeedResult] = field(default_factory=dict)
    domain: str | None = None
    steps_per_phase: dict[str, int] | None = None
    eval_episodes: int | None = None
    final_eval_episodes: int | None = None
    reference_scores: list[float] | None = None
    """(random, expert) returns that map to scores 0 and 100."""
    tuning: dict[str, Any] | None = None
    """What ``hypergradient=auto`` timed and chose."""
    return_mean: float | None = None
    return_std: float | None = None
    score_mean: float | None = None
    score_std: float | None = None
    last3_score_mean: float | None = None
    last3_score_std: float | None = None
    success_metric: str | None = None
    success_mean: float | None = None
    success_std: float | None = None
    wall_time_s: float | None = None
    train_time_s: float | None = None
    compile_time_s: float | None = None
    updates: int | None = None
    updates_per_s_per_seed: float | None = None
    updates_per_s_total: float | None = None
    evaluated_with: dict[str, str] = field(default_factory=dict)
    """Simulator package versions the evaluations ran with."""
    episode_returns: dict[str, list[float]] | None = None
    """Per seed, each episode's return: set by a re-evaluation (`vaco eval`), where a seed's
    spread (a few early falls beside many full episodes, or returns spread evenly) says how
    its policy fails; a training run's result.json leaves it out."""
    episode_lengths: dict[str, list[int]] | None = None
    """Per seed, each episode's length in steps, beside ``episode_returns`` (a fall shows as
    a short episode); set by a re-evaluation only, as ``episode_returns`` is."""
    commit: str | None = None
    machine: str | None = None

    def seed(self, seed: int) -> SeedResult | None:
        return self.per_seed.get(seed)

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "per_seed":
                value = {str(s): entry.to_dict() for s, entry in value.items()}
            elif (value is None and f.default is not dataclasses.MISSING) or (
                f.name == "evaluated_with" and not value
            ):
                continue  # an unset optional field; a required one (env_id) is kept, as null
            data[f.name] = value
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunResult:
        known = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in data.items() if k in known}
        values["per_seed"] = {
            int(s): SeedResult.from_dict(entry) for s, entry in data.get("per_seed", {}).items()
        }
        return cls(**values)

    @classmethod
    def read(cls, path: str | Path) -> RunResult:
        try:
            return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise VacoError(
                f"{path}: not a readable result.json ({err}); train the run again"
            ) from None

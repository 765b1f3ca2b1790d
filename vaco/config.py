"""`RunConfig`, what a user asks of one run, apart from everything it resolves to.

It imports no JAX, so that the command line parses (and answers ``--help``) without loading
the numerical stack; `vaco.loop.run` resolves a config into a `Run`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import tyro
from tyro.constructors import PrimitiveConstructorSpec

from vaco.errors import VacoError

RewardMode = Literal["auto", "none", "locomotion", "antmaze"]
"""How rewards are transformed before training: auto (by domain), none, locomotion (IQL's
1000 / (max return - min return)) or antmaze (r - 1)."""


def _seeds_from_args(args: list[str]) -> tuple[int, ...]:
    try:
        return tuple(int(s) for a in args for s in a.split(",") if s.strip())
    except ValueError as exc:
        raise ValueError(f"seeds must be integers, e.g. 0,1,2 (got {' '.join(args)})") from exc


Seeds = Annotated[
    tuple[int, ...],
    PrimitiveConstructorSpec(
        nargs="*",
        metavar="SEED[,SEED...]",
        instance_from_str=_seeds_from_args,
        is_instance=lambda x: isinstance(x, tuple),
        str_from_instance=lambda seeds: [",".join(map(str, seeds))],
    ),
]
"""Seeds on the command line: ``--seeds 0,1,2`` or ``--seeds 0 1 2``."""


@dataclass(frozen=True)
class RunConfig:
    """One training run: an algorithm, a dataset and its seeds."""

    algo: Annotated[str, tyro.conf.Suppress] = "vaco"
    """Algorithm name (on the command line, ``vaco train ALGO``; `vaco.algos.ALGORITHMS`)."""
    dataset: str = "projectile"
    """An hdf5 path, a Minari id or a built-in name."""
    seeds: Seeds = (0, 1, 2)
    """Seeds trained side by side."""
    steps: int = 5000
    """Updates per phase (two-phase algorithms run a value phase first; see each config)."""
    chunk: int = 500
    """Updates per compiled call; logging, evaluation and checkpoints happen between chunks."""
    eval_every: int = 0
    """Evaluate every this many global steps in policy phases; 0: only at each phase's end."""
    eval_episodes: int | None = None
    """Evaluation episodes per seed; default: the domain's (100 for AntMaze, else 10)."""
    final_eval_episodes: int | None = None
    """Episodes per seed of each policy phase's last evaluation, the one a run is scored by
    (default: eval_episodes); more episodes there make the final score less noisy."""
    env: str | None = None
    """Evaluation environment; default: the dataset's metadata."""
    ref_min: float | None = None
    """Reference min score for normalisation (with ref_max); default: the dataset's."""
    ref_max: float | None = None
    """Reference max score for normalisation (with ref_min); default: the dataset's."""
    options: Annotated[dict[str, Any], tyro.conf.Suppress] = field(default_factory=dict)
    """Overrides of the algorithm's config fields (``vaco train ALGO --FIELD VALUE``, or
    ``options:`` in a YAML file)."""
    tensorboard: bool = True
    """Write TensorBoard event files."""
    tensorboard_dir: str | None = None
    """Where TensorBoard event files go (default OUT/tb)."""
    parallel: Literal["auto", "vmap", "processes"] = "auto"
    """How seeds run side by side: vmap (one program), processes (one single-threaded process
    per core) or auto (processes on a multi-core CPU with several seeds, else vmap)."""

    def __post_init__(self) -> None:
        positive = {
            "steps": self.steps,
            "chunk": self.chunk,
            "eval_episodes": self.eval_episodes,
            "final_eval_episodes": self.final_eval_episodes,
        }
        for name, value in positive.items():
            if value is not None and value < 1:
                raise VacoError(f"{name} must be at least 1 (got {value})")
        if self.eval_every < 0:
            raise VacoError(
                f"eval_every must be 0 (phase ends only) or positive (got {self.eval_every})"
            )
        if not self.seeds:
            raise VacoError("no seeds given; pass e.g. --seeds 0,1,2")
        if len(set(self.seeds)) != len(self.seeds) or min(self.seeds) < 0:
            raise VacoError(f"seeds must be distinct and non-negative (got {list(self.seeds)})")
        if (self.ref_min is None) != (self.ref_max is None):
            raise VacoError("give both --ref-min and --ref-max, or neither")
        if self.parallel not in ("auto", "vmap", "processes"):
            raise VacoError(f"unknown parallel mode '{self.parallel}'; use auto, vmap or processes")

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["seeds"] = list(self.seeds)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise VacoError(f"unknown run settings {sorted(unknown)}; known: {sorted(known)}")
        values = dict(data)
        if "seeds" in values:
            seeds = values["seeds"]
            values["seeds"] = tuple(int(s) for s in ([seeds] if isinstance(seeds, int) else seeds))
        return cls(**values)

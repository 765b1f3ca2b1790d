"""Medium-expert data with an episode's start-up rows re-mixed as VACO's weights mix them.

On walker2d-medium-expert `vaco-cos`'s policies fall early in a few of their 50 final
episodes, where IQL's do not, and its weights put the first 100 steps of every episode at the
bound's floor: the expert half's first 100 steps get 1.6% of the weight and the medium half's
3.0% (seed 3, `vaco data score`; benchmarks/results/vaco-design.md). The first 100 steps are
12% of the expert half's rows, so the data the policy clones holds the expert's start-up at
about 0.15 of its share of the expert rows, and an episode's start is mostly medium
behaviour, 1.9 medium start-up rows for each expert one.

This writes that profile as plain data, from the tier's expert half and whole episodes, so
that plain BC on it tells whether the profile alone makes a policy fall:

- ``--keep-start F``: each expert episode keeps its first ``--steps`` rows with probability F,
  and starts at step ``--steps`` otherwise (an expert episode that ends before then is left
  out);
- ``--medium-start R``: the first ``--steps`` rows of randomly chosen medium episodes are
  added, R of them for each expert start-up row kept, each segment ended by a timeout.

Every kept piece is a contiguous run of its episode, so `next_observations` still continue
inside each episode. The medium rows come first and the expert ones after them, and the
metadata's ``part_tiers`` and ``part_transitions`` say so, as a recorded tier's do.

    python -m benchmarks.startup_mix datasets/Walker2d-v5-medium-expert.hdf5 \
        datasets/Walker2d-v5-medium-expert-start_vaco.hdf5 --keep-start 0.15 --medium-start 1.9
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from vaco.data.checks import row_tiers
from vaco.data.d4rl import write_hdf5
from vaco.data.dataset import TRANSITION_KEYS, Dataset
from vaco.data.sources import load_dataset
from vaco.errors import VacoError


def segments(
    dataset: Dataset, keep_start: float, medium_start: float, steps: int, seed: int
) -> tuple[list[tuple[int, int]], list[tuple[int, int]], int]:
    """The (begin, end) row ranges of the medium segments and of the expert episodes kept,
    and how many expert rows in an episode's first ``steps`` steps are kept."""
    tiers = row_tiers(dataset)
    if tiers is None or not {"medium", "expert"} <= set(np.unique(tiers)):
        raise VacoError(
            f"{dataset.info.name} does not say which rows are medium and which expert "
            "(its part_tiers metadata); give a medium-expert tier vaco recorded"
        )
    rng = np.random.default_rng(seed)
    begins = dataset.episode_starts
    ends = begins + dataset.episode_lengths
    tier_of = tiers[begins]
    expert: list[tuple[int, int]] = []
    kept_start_rows = 0
    for b, e in zip(begins[tier_of == "expert"], ends[tier_of == "expert"], strict=True):
        if rng.random() < keep_start:
            expert.append((int(b), int(e)))
            kept_start_rows += min(steps, int(e - b))
        elif e - b > steps:
            expert.append((int(b + steps), int(e)))
    medium: list[tuple[int, int]] = []
    target, taken = medium_start * kept_start_rows, 0
    order = rng.permutation(np.flatnonzero(tier_of == "medium"))
    for episode in order:
        if taken >= target:
            break
        b = int(begins[episode])
        e = min(int(ends[episode]), b + steps)
        medium.append((b, e))
        taken += e - b
    return sorted(medium), expert, kept_start_rows


def remix(
    dataset: Dataset, keep_start: float, medium_start: float, steps: int = 100, seed: int = 0
) -> Dataset:
    """The dataset of `segments`: medium start-up segments, then the expert episodes kept."""
    medium, expert, expert_start = segments(dataset, keep_start, medium_start, steps, seed)
    pieces = medium + expert
    rows = np.concatenate([np.arange(b, e) for b, e in pieces])
    lengths = np.array([e - b for b, e in pieces])
    arrays = {key: getattr(dataset, key)[rows].copy() for key in TRANSITION_KEYS}
    last = np.cumsum(lengths) - 1
    # a segment cut before its episode ended is a truncation, not a termination
    arrays["timeouts"][last] = np.maximum(arrays["timeouts"][last], 1.0 - arrays["terminals"][last])
    starts = np.concatenate([[0], last[:-1] + 1]).astype(np.int64)
    n_medium = int(sum(e - b for b, e in medium))
    extra = {
        **dataset.info.extra,
        "part_tiers": ["medium", "expert"],
        "part_transitions": [n_medium, int(len(rows)) - n_medium],
        "startup_mix": {
            "from": dataset.info.name,
            "keep_start": keep_start,
            "medium_start": medium_start,
            "steps": steps,
            "seed": seed,
            "expert_start_rows": expert_start,
            "medium_start_rows": n_medium,
        },
    }
    info = dataclasses.replace(dataset.info, extra=extra)
    return dataset.replace(**arrays, episode_starts=starts, info=info)


def main(argv: list[str] | None = None) -> int:
    from vaco.cli import print_recorded

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset", help="a medium-expert tier vaco recorded")
    parser.add_argument("out", help="the hdf5 file to write")
    parser.add_argument("--keep-start", type=float, default=1.0)
    parser.add_argument("--medium-start", type=float, default=0.0)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        if not 0.0 <= args.keep_start <= 1.0 or args.medium_start < 0.0 or args.steps < 1:
            raise VacoError("give --keep-start in [0, 1], --medium-start >= 0 and --steps >= 1")
        remixed = remix(
            load_dataset(args.dataset, download=False),
            args.keep_start,
            args.medium_start,
            args.steps,
            args.seed,
        )
        out = write_hdf5(remixed, Path(args.out))
    except VacoError as err:
        print(f"startup_mix: error: {err}", file=sys.stderr)
        return 2
    print_recorded(out, remixed)
    mix = remixed.info.extra["startup_mix"]
    n = remixed.n_transitions
    print(
        f"  rows in an episode's first {args.steps} steps: expert {mix['expert_start_rows']} "
        f"({mix['expert_start_rows'] / n:.2%}), medium {mix['medium_start_rows']} "
        f"({mix['medium_start_rows'] / n:.2%})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""A dataset resampled by a VACO run's meta weights: what weighted BC trains on, as plain data.

`vaco data score RUN --out DIR` writes each transition's meta weight (``DIR/weights.npz``).
This draws as many rows as the dataset has, with replacement, with probability proportional
to a weight, and writes them (in their original order) as a D4RL-layout hdf5 file, so that
plain BC on it (`vaco train bc` or a sweep) trains on the distribution VACO's final weights
put on the data, without VACO's bi-level dynamics:

- ``--mode weights``: each row's own meta weight;
- ``--mode tiers``: the weights' total on each tier (expert, medium) spread evenly over that
  tier's rows, so the two tiers keep their shares and every row inside a tier weighs the same;
- ``--mode awr``: IQL's policy weights ``min(exp(beta A), 100)`` from the same run's critic
  (``transition_advantage``, Q - V), on every row: IQL's policy extraction as data;
- ``--mode tiers-awr``: the tiers' shares of ``tiers``, spread inside each tier by IQL's
  weights, so the tiers are ranked as VACO ranks them and the actions inside a tier as IQL
  ranks them.

BC on the first two tells whether VACO's score comes from how much weight each tier gets or
from how the weights are spread inside a tier; the last two, whether ranking the actions
inside a tier adds what ranking the tiers cannot (issue 19, benchmarks/results/vaco-design.md). The
rows' episode boundaries are those of the rows drawn, so episode statistics of the output
mean nothing; only its transitions do.

    python -m benchmarks.resample_by_weights datasets/Hopper-v5-medium-expert.hdf5 \
        DIR/weights.npz datasets/Hopper-v5-medium-expert-vacow.hdf5 --mode weights
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from vaco.analysis.scoring import iql_weights
from vaco.data.d4rl import write_hdf5
from vaco.data.dataset import TRANSITION_KEYS, Dataset
from vaco.data.sources import load_dataset
from vaco.errors import VacoError

MODES = ("weights", "tiers", "awr", "tiers-awr")


def row_probabilities(scores: dict[str, np.ndarray], mode: str) -> np.ndarray:
    """Each row's probability of being drawn, from `vaco data score`'s ``weights.npz``."""
    weights = np.asarray(scores["transition_weight"], dtype=np.float64)
    if mode == "weights":
        return weights / weights.sum()
    if mode in ("awr", "tiers-awr"):
        inside = iql_weights(np.asarray(scores["transition_advantage"])).astype(np.float64)
    else:
        inside = np.ones_like(weights)
    if mode == "awr":
        return inside / inside.sum()
    tiers = np.asarray(scores["episode_tier"])[np.asarray(scores["episode_id"])]
    probs = np.empty_like(weights)
    for tier in np.unique(tiers):
        rows = tiers == tier
        probs[rows] = weights[rows].sum() * inside[rows] / inside[rows].sum()
    return probs / probs.sum()


def resample(dataset: Dataset, probs: np.ndarray, seed: int) -> Dataset:
    """``len(dataset)`` rows drawn with replacement by ``probs``, kept in their original order."""
    rng = np.random.default_rng(seed)
    rows = np.sort(rng.choice(len(probs), size=len(probs), replace=True, p=probs))
    arrays = {key: getattr(dataset, key)[rows].copy() for key in TRANSITION_KEYS}
    arrays["timeouts"][-1] = max(arrays["timeouts"][-1], 1.0 - arrays["terminals"][-1])
    ends = np.flatnonzero((arrays["terminals"] > 0) | (arrays["timeouts"] > 0))
    starts = np.concatenate([[0], ends[:-1] + 1]).astype(np.int64)
    info = dataclasses.replace(
        dataset.info,
        extra={**dataset.info.extra, "resampled_from": dataset.info.name, "resample_seed": seed},
    )
    return dataset.replace(**arrays, episode_starts=starts, info=info)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset", help="the dataset the weights were scored on")
    parser.add_argument("weights", help="weights.npz from `vaco data score`")
    parser.add_argument("out", help="the hdf5 file to write")
    parser.add_argument("--mode", choices=MODES, default="weights")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        dataset = load_dataset(args.dataset, download=False)
        with np.load(args.weights) as f:
            scores = {key: f[key] for key in f.files}
        if len(scores["transition_weight"]) != len(dataset.rewards):
            raise VacoError(
                f"{args.weights} scores {len(scores['transition_weight'])} rows and "
                f"{args.dataset} has {len(dataset.rewards)}; score this dataset with vaco data score"
            )
        probs = row_probabilities(scores, args.mode)
        out = write_hdf5(resample(dataset, probs, args.seed), args.out)
    except VacoError as err:
        print(f"resample_by_weights: error: {err}", file=sys.stderr)
        return 2
    tiers = np.asarray(scores["episode_tier"])[np.asarray(scores["episode_id"])]
    shares = {str(t): round(float(probs[tiers == t].sum()), 3) for t in np.unique(tiers)}
    print(f"{out}: {len(probs)} rows drawn ({args.mode}); probability by tier {shares}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

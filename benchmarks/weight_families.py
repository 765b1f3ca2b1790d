"""Issue 19, point 3: which weights, as a function of the critic's values alone, can meet the
point's thresholds at all, and what do they give up to meet them?

    python -m benchmarks.weight_families RUN [RUN ...] [--state policy|value] [--tag NAME]

Each RUN is a stored VACO cell (its critic is kept; its own weights are scored beside). Over
every transition of its dataset the family

    w  proportional to  exp(clip(g z(Q(s, pi(s))) + b z(Q(s, a) - V(s)), median -+ log(r) / 2))

is scored for a grid of (g, b, r): g weighs the state's value under the cell's policy, b
IQL's advantage, z() standardises over the dataset, and r bounds any two weights' ratio as
VACO's ``weight_ratio`` does. Both inputs are what VACO's meta network may see (the critic's
Q and V at the sample's state and action; Q(s, pi(s)) is the objective's own value), nothing
from other rows of the episode. ``meta_entropy`` tau with ``action_term`` c over the
weighted states makes VACO's optimum this family at g = 1 / tau, b = c / tau. With
``--state value`` the state's value is the critic's V(s) instead of Q(s, pi(s)): the input of
``bc-state-adv`` (vaco/algos/weighted.py), which applies a member as it is, on a frozen critic.
For each member: the expert half's share (medium-expert tiers), Pearson(episode mean weight,
return), Pearson(weight, Q - V) inside episodes, the effective share, the top tenth's share
and the share on the best tenth of episodes by return (10% BC's rows).
With ``--member g,b,r`` the cell's own weights are also set against that member applied
as `bc-state-adv` applies it, on the same training-sized batches: Pearson of the log weights,
the slope of the cell's log weights on the member's, and both weightings' quantiles and
statistics. It says whether VACO aimed at a member learned its ranking, its sharpness, or
neither.
A member passes point 3 when it puts at least 65% of the weight on every medium-expert tier's
expert half and its episode means have Pearson at least 0.5 with the return on every tier.
Writes benchmarks/results/weight-families-TAG.json.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from typing import Any

import jax.numpy as jnp
import numpy as np

from benchmarks.common import write_result
from benchmarks.throughput import numpy_matmul_ceiling
from benchmarks.weight_fit import weight_stats
from vaco.algos.weighted import state_advantage_weights
from vaco.analysis.scoring import WEIGHT_QUANTILES
from vaco.analysis.weights import batch_rows, load_vaco_seed, pearson, sample_weights
from vaco.data import device_arrays
from vaco.errors import VacoError

EXPERT_SHARE_FLOOR = 0.65
"""Point 3: the expert half's least share of the weight on medium-expert."""
EPISODE_PEARSON_FLOOR = 0.5
"""Point 3: the least Pearson(episode mean weight, return) on every tier."""
STATE_SCALES = (0.0, 0.5, 1.0, 2.0, 4.0)
ADVANTAGE_SCALES = (0.5, 1.0, 2.0, 4.0, 8.0)
RATIOS = (20.0, 100.0, 1000.0)


def family_weights(state: np.ndarray, advantage: np.ndarray, g: float, b: float, r: float):
    """Mean-1 weights ``exp(g z(state) + b z(advantage))``, clipped to a ratio ``r``: the
    weights `bc-state-adv` trains with on a batch (`state_advantage_weights`), over all rows."""
    w = state_advantage_weights(jnp.asarray(state), jnp.asarray(advantage), g, b, r)
    return np.asarray(w, dtype=np.float64)


def passes(stats: dict[str, Any]) -> bool:
    expert = stats["tier_shares"].get("expert")
    ranked = stats["pearson_episode_weight_return"] >= EPISODE_PEARSON_FLOOR
    return ranked and (expert is None or expert >= EXPERT_SHARE_FLOOR)


STATE_INPUTS = ("policy", "value")
"""The state's value in the family: Q(s, pi(s)) under the cell's policy, or the critic's V(s)."""


def batchwise_member(
    state: np.ndarray, advantage: np.ndarray, g: float, b: float, r: float, batch_size: int
) -> np.ndarray:
    """The member's weights as `bc-state-adv` trains with them: standardised, clipped and
    normalised within each of `batch_rows`'s batches, not over the whole dataset."""
    w = np.zeros(len(state))
    for idx in batch_rows(len(state), batch_size):
        w[idx] = family_weights(state[idx], advantage[idx], g, b, r)
    return w


def against_member(
    own: np.ndarray,
    member: np.ndarray,
    rows: dict[str, np.ndarray],
    episodes: np.ndarray,
    dataset: Any,
) -> dict[str, Any]:
    """How the cell's own weights ``own`` stand to ``member``'s, row by row."""
    log_own, log_member = np.log(own), np.log(member)
    return {
        "pearson_log_weights": pearson(log_own, log_member),
        "slope_log_own_on_log_member": float(np.polyfit(log_member, log_own, 1)[0]),
        "own_quantiles": [round(float(x), 4) for x in np.quantile(own, WEIGHT_QUANTILES)],
        "member": weight_stats(member, rows, episodes, dataset),
    }


def scan(
    run_dir: str, state_input: str = "policy", member: tuple[float, float, float] | None = None
) -> dict[str, Any]:
    run, state, seed = load_vaco_seed(run_dir)
    dataset = run.dataset
    data = device_arrays(run.prep.apply(dataset))
    rows = sample_weights(run.algo, state, data, run.algo.config.batch_size)
    episodes = dataset.episode_ids
    value = rows["policy_value"] if state_input == "policy" else rows["q"] - rows["advantage"]
    members = []
    for g, b, r in itertools.product(STATE_SCALES, ADVANTAGE_SCALES, RATIOS):
        w = family_weights(value, rows["advantage"], g, b, r)
        stats = weight_stats(w, rows, episodes, dataset)
        members.append({"g": g, "b": b, "r": r, **stats, "passes": passes(stats)})
    own_weight = rows["weight"] / rows["weight"].mean()
    own = weight_stats(own_weight, rows, episodes, dataset)
    tier = {
        "run": run_dir,
        "seed": seed,
        "dataset": dataset.info.name,
        "state_input": state_input,
        "own": own,
        "family": members,
    }
    if member is not None:
        batch = run.algo.config.batch_size
        target = batchwise_member(value, rows["advantage"], *member, batch)
        tier["against_member"] = {
            "g": member[0],
            "b": member[1],
            "r": member[2],
            **against_member(own_weight, target, rows, episodes, dataset),
        }
    return tier


def summary_lines(tiers: list[dict[str, Any]]) -> list[str]:
    """One line per member that passes on every tier, then the best-ordering such member."""
    lines = []
    for i, member in enumerate(tiers[0]["family"]):
        cells = [t["family"][i] for t in tiers]
        if not all(c["passes"] for c in cells):
            continue
        inside = min(c["pearson_advantage_inside_episodes"] for c in cells)
        lines.append(
            f"g {member['g']:g} b {member['b']:g} r {member['r']:g}: passes on every tier; "
            f"least inside-episode Pearson with Q - V {inside:+.2f}, effective share "
            + " ".join(f"{c['effective_share']:.2f}" for c in cells)
        )
    return lines


def parse_member(text: str | None) -> tuple[float, float, float] | None:
    """``"g,b,r"`` -> (g, b, r); ValueError unless three numbers."""
    if text is None:
        return None
    g, b, r = (float(x) for x in text.split(","))
    return g, b, r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="stored VACO run directories (grid cells)")
    ap.add_argument(
        "--state", choices=STATE_INPUTS, default="policy", help="the state's value in the family"
    )
    ap.add_argument(
        "--member", default=None, metavar="G,B,R", help="set the cell's weights against this member"
    )
    ap.add_argument("--tag", default=None)
    args = ap.parse_args(argv)
    try:
        member = parse_member(args.member)
    except ValueError:
        print(
            f"error: --member {args.member!r}: give three numbers, g,b,r (4,2,1000)",
            file=sys.stderr,
        )
        return 2
    gflops = numpy_matmul_ceiling(3)
    print(f"host: 2048^3 matmul {gflops:.0f} GFLOP/s", flush=True)
    try:
        tiers = [scan(path, args.state, member) for path in args.runs]
    except VacoError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for tier in tiers:
        own = tier["own"]
        print(
            f"{tier['dataset']}: the cell's own weights: tiers {own['tier_shares']}, episode "
            f"Pearson {own['pearson_episode_weight_return']:+.2f}, inside "
            f"{own['pearson_advantage_inside_episodes']:+.2f}, effective share "
            f"{own['effective_share']:.3f}, top tenth {own['top_tenth_share']:.2f}"
        )
        if "against_member" in tier:
            vs, target = tier["against_member"], tier["against_member"]["member"]
            print(
                f"  against the member ({member}): Pearson of log weights "
                f"{vs['pearson_log_weights']:+.3f}, slope {vs['slope_log_own_on_log_member']:.2f}; "
                f"the member's episode Pearson {target['pearson_episode_weight_return']:+.2f}, "
                f"effective share {target['effective_share']:.3f}, top tenth "
                f"{target['top_tenth_share']:.2f}\n  quantiles {list(WEIGHT_QUANTILES)}: own "
                f"{vs['own_quantiles']}, member {target['quantiles']}"
            )
    lines = summary_lines(tiers)
    print("\n".join(lines) if lines else "no member passes on every tier")
    if args.tag:
        write_result(f"weight-families-{args.tag}", {"tiers": tiers, "matmul_gflops": gflops})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

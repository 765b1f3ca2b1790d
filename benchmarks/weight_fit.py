"""Issue 19, point 4: what does a VACO configuration's meta network fit, on a critic that is
already trained? A screen of the weights, before a grid cell spends an hour on the score.

    python -m benchmarks.weight_fit RUN --steps 10000 --set meta_use_policy_advantage=true \\
        [--set KEY=VALUE ...] [--bc-warmup 0] [--tag NAME]

RUN is a stored two-phase VACO run (a grid cell). Its bi-level phase keeps the critic frozen,
so its final critic is the one every bi-level step saw. The screen keeps that critic, starts
a fresh policy and meta network, and runs ``--steps`` of VACO's own bi-level update
(`VACO.bilevel_update`) with the run's config changed by ``--set`` (YAML values), at the
run's own bi-level length for the noise and learning-rate schedules. ``--bc-warmup N`` first
trains the fresh policy by plain BC for N steps (its optimiser restarted after). Every
``--every`` steps, over every transition of the dataset: the weights' quantiles,
Pearson(weight, Q - V) over all rows and inside episodes (each episode's mean taken out),
Pearson(weight, Q(s, pi(s))), Pearson(episode mean weight, return), the effective share,
the top tenth's share of the weight, the share on the best tenth of episodes by return (the
rows 10% BC trains on) and each behaviour tier's share (medium-expert mixtures); the same
for IQL's ``exp(3 A)`` on the critic once.
Writes benchmarks/results/weight-fit-TAG.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import yaml

from benchmarks.common import write_result
from benchmarks.throughput import numpy_matmul_ceiling
from vaco.algos import make_algorithm
from vaco.algos.base import init_net
from vaco.algos.vaco import VACO
from vaco.analysis.scoring import (
    WEIGHT_QUANTILES,
    effective_share,
    iql_weights,
    top_share,
    within_episode_pearson,
)
from vaco.analysis.weights import load_vaco_seed, pearson, sample_weights
from vaco.data import device_arrays
from vaco.data.checks import row_tiers
from vaco.data.dataset import best_episode_ids, rows_of_episodes
from vaco.data.sampling import sample_batch
from vaco.errors import VacoError
from vaco.loop.diagnostics import weight_shares


def parse_sets(pairs: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` pairs, each value read as YAML."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise VacoError(f"--set {pair!r}: give KEY=VALUE, e.g. --set meta_lr=1e-5")
        out[key] = yaml.safe_load(value)
    return out


def weight_stats(
    weight: np.ndarray, rows: dict[str, np.ndarray], episodes: np.ndarray, dataset: Any
) -> dict[str, Any]:
    ep_weight = np.bincount(episodes, weights=weight) / dataset.episode_lengths
    # the rows 10% BC trains on (`vaco data filter --best 0.1`): ranking by return at its best
    best_rows = rows_of_episodes(dataset, best_episode_ids(dataset.episode_returns, 0.1))
    tiers = row_tiers(dataset)
    return {
        "tier_shares": {} if tiers is None else weight_shares(weight, tiers),
        "quantiles": [round(float(x), 4) for x in np.quantile(weight, WEIGHT_QUANTILES)],
        "pearson_advantage": pearson(weight, rows["advantage"]),
        "pearson_advantage_inside_episodes": within_episode_pearson(
            weight, rows["advantage"], episodes
        ),
        "pearson_q_pi": pearson(weight, rows["policy_value"]),
        "pearson_episode_weight_return": pearson(ep_weight, dataset.episode_returns),
        "effective_share": effective_share(weight),
        "top_tenth_share": top_share(weight),
        "best_tenth_episodes_share": float(weight[best_rows].sum() / weight.sum()),
    }


def screen(
    run_dir: str, steps: int, sets: dict[str, Any], bc_warmup: int, every: int, key: int
) -> dict[str, Any]:
    run, trained, seed = load_vaco_seed(run_dir)
    if run.algo.config.schedule != "two-phase":
        raise VacoError(
            f"{run_dir}: a joint-schedule run's critic moves with its policy; give a two-phase run"
        )
    known = {f.name for f in dataclasses.fields(run.algo.config)}
    unknown = sorted(set(sets) - known)
    if unknown:
        raise VacoError(
            f"--set {', '.join(unknown)}: not a VACO option; see `vaco train vaco --help`"
        )
    if every < 1 or steps < every or steps % every or bc_warmup % 1000:
        raise VacoError(
            f"--steps {steps} must be a positive multiple of --every {every}, and --bc-warmup "
            f"{bc_warmup} a multiple of 1000 (its chunk)"
        )
    cfg = dataclasses.replace(run.algo.config, **sets)
    obs_dim, act_dim = run.algo.obs_dim, run.algo.act_dim
    algo = make_algorithm("vaco", obs_dim, act_dim, dataclasses.asdict(cfg))
    assert isinstance(algo, VACO)
    dataset = run.dataset
    data = device_arrays(run.prep.apply(dataset))
    episodes = dataset.episode_ids
    total = run.run.steps
    k_init, k_bc, k_run = jax.random.split(jax.random.PRNGKey(key), 3)
    state = algo.init(k_init)._replace(critic=trained.critic)
    batch_size = cfg.batch_size

    if bc_warmup:

        @jax.jit
        def bc_chunk(policy: Any, k: jax.Array) -> Any:
            def body(p: Any, kk: jax.Array) -> tuple[Any, None]:
                batch = sample_batch(data, kk, batch_size)
                p, _ = algo.policy.weighted_step(p, batch, jnp.ones(batch_size))
                return p, None

            return jax.lax.scan(body, policy, jax.random.split(k, 1000))[0]

        policy = state.policy
        for k in jax.random.split(k_bc, bc_warmup // 1000):
            policy = bc_chunk(policy, k)
        state = state._replace(policy=init_net(algo.policy.opt, policy.params))

    @jax.jit
    def chunk(st: Any, k: jax.Array) -> tuple[Any, Any]:
        def body(s: Any, kk: jax.Array) -> tuple[Any, Any]:
            kb, ku = jax.random.split(kk)
            s, m = algo.bilevel_update(s, sample_batch(data, kb, batch_size), ku, total)
            return s, (m["weight_ess"], m["bc_mse"])

        return jax.lax.scan(body, st, jax.random.split(k, every))

    iql = iql_weights(sample_weights(algo, state, data, batch_size)["advantage"])
    curve = []
    done = 0
    start = time.perf_counter()
    for k in jax.random.split(k_run, steps // every):
        state, (ess, mse) = chunk(state, k)
        done += every
        rows = sample_weights(algo, state, data, batch_size)
        stats = weight_stats(rows["weight"], rows, episodes, dataset)
        stats |= {"step": done, "batch_ess": float(ess[-1]), "bc_mse": float(np.mean(mse))}
        curve.append(stats)
        print(
            f"{done:6d}  q {stats['quantiles']}  A {stats['pearson_advantage']:+.3f} "
            f"inside {stats['pearson_advantage_inside_episodes']:+.3f}  "
            f"Qpi {stats['pearson_q_pi']:+.3f}  ep-return {stats['pearson_episode_weight_return']:+.3f}  "
            f"ess {stats['effective_share']:.3f}  top10 {stats['top_tenth_share']:.3f}  "
            f"bc_mse {stats['bc_mse']:.3f}  tiers {stats['tier_shares']}",
            flush=True,
        )
    rows = sample_weights(algo, state, data, batch_size)
    return {
        "run": run_dir,
        "seed": seed,
        "dataset": dataset.info.name,
        "steps": steps,
        "bilevel_length": total,
        "bc_warmup": bc_warmup,
        "set": sets,
        "seconds": time.perf_counter() - start,
        "iql_weights": weight_stats(iql / iql.mean(), rows, episodes, dataset),
        "curve": curve,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a stored two-phase VACO run directory (a grid cell)")
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--every", type=int, default=2500, help="steps between weight passes")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--bc-warmup", type=int, default=0, help="plain BC steps before (0: none)")
    ap.add_argument("--key", type=int, default=0, help="seed of the fresh policy and meta net")
    ap.add_argument("--tag", default=None)
    args = ap.parse_args(argv)
    gflops = numpy_matmul_ceiling(3)
    print(f"host: 2048^3 matmul {gflops:.0f} GFLOP/s", flush=True)
    try:
        sets = parse_sets(args.set)
        result = screen(args.run, args.steps, sets, args.bc_warmup, args.every, args.key)
    except VacoError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    result["matmul_gflops"] = gflops
    print("IQL exp(3A) on the critic:", result["iql_weights"])
    if args.tag:
        write_result(f"weight-fit-{args.tag}", result)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

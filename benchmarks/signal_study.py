"""Issue 19, point 2: does the one-step hypergradient rank data quality before a meta network
fits it?

    python -m benchmarks.signal_study --critic RUNS/iql/seed0 --policy RUNS/bc/seed0 \
        [--batches 100] [--name hopper-me]

Takes a trained IQL run (its critic's Q and V) and a BC run on the same dataset, and computes
every per-sample signal of `vaco.analysis.signal` on random batches of the dataset, at two
policies: the trained BC policy (where VACO's policy ends up near) and a freshly initialised
one (where VACO's bi-level phase starts). For each signal it reports its Pearson correlation
with the first-order advantage (``local``), with ``Q - V`` and with the row's episode return;
the Pearson correlation of the per-episode mean signal with the episode's return; and, on a
medium-expert mixture, the AUROC of expert rows against medium rows. Writes
benchmarks/results/signal-study-NAME.json.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks.common import write_result
from vaco.analysis.scoring import auroc
from vaco.analysis.signal import SIGNALS, batch_signals
from vaco.analysis.weights import pearson, seed_state
from vaco.data import device_arrays
from vaco.data.checks import row_tiers
from vaco.errors import VacoError
from vaco.loop.run import load_run

JUDGED = (*SIGNALS, "q", "v", "advantage")
"""Everything scored: the signals, and the critic's own values beside them."""


def per_row_signals(
    critic_dir: str, policy_dir: str, batches: int, seed: int | None = None, rng_seed: int = 0
) -> dict[str, Any]:
    """The signals of ``batches`` random batches of the critic run's dataset, at the BC run's
    policy and at a fresh policy, with each row's tier and episode return."""
    critic_run = load_run(critic_dir)
    policy_run = load_run(policy_dir)
    run = critic_run.run
    if not hasattr(run.algo, "value"):
        raise VacoError(f"{critic_dir}: a {run.run.algo} run has no IQL critic; pass an iql run")
    if policy_run.run.dataset.info.name != run.dataset.info.name or not np.allclose(
        policy_run.run.prep.obs_mean, run.prep.obs_mean
    ):
        raise VacoError(f"{policy_dir} trained on other data than {critic_dir}")
    critic_state, seed = seed_state(critic_run, seed)
    policy_state, _ = seed_state(policy_run, seed)
    algo, batch_size = run.algo, run.config.batch_size
    data = device_arrays(run.prep.apply(run.dataset))
    q_params, v_params = critic_state.critic.q.params, critic_state.critic.v.params
    policies = {
        "bc": policy_state.policy.params,
        "init": algo.policy.init(jax.random.PRNGKey(rng_seed), algo.obs_dim).params,
    }
    eta = float(getattr(run.config, "lr", 3e-4))

    @jax.jit
    def score(params: Any, idx: jax.Array) -> dict[str, jax.Array]:
        return batch_signals(
            algo.policy.net.apply,
            lambda o, a: algo.value.min_q(q_params, o, a),
            lambda o: algo.value.value.apply(v_params, o),
            params,
            data.observations[idx],
            data.actions[idx],
            eta,
        )

    n = run.dataset.n_transitions
    rows = np.random.default_rng(rng_seed).choice(
        n, size=min(n, batches * batch_size), replace=False
    )
    rows = rows[: len(rows) // batch_size * batch_size]
    out: dict[str, Any] = {"rows": rows, "seed": seed, "dataset": run.dataset, "eta": eta}
    out["batch_size"] = batch_size
    for name, params in policies.items():
        parts = [score(params, jnp.asarray(idx)) for idx in rows.reshape(-1, batch_size)]
        out[name] = {k: np.concatenate([np.asarray(p[k]) for p in parts]) for k in parts[0]}
    return out


def judge(
    values: dict[str, np.ndarray], rows: np.ndarray, dataset: Any, batch_size: int
) -> dict[str, Any]:
    """Each signal's correlations with the references and the returns, and its AUROC."""
    episode = dataset.episode_ids[rows]
    row_return = dataset.episode_returns[episode]
    tiers = row_tiers(dataset)
    expert = None if tiers is None else tiers[rows] == "expert"
    counts = np.bincount(episode, minlength=dataset.n_episodes)
    seen = counts >= 3  # episodes with a few sampled rows, for per-episode means
    judged: dict[str, Any] = {}
    for name in JUDGED:
        x = values[name]
        ep_mean = np.bincount(episode, weights=x, minlength=dataset.n_episodes)[seen] / counts[seen]
        entry = {
            "pearson_local": pearson(x, values["local"]),
            "pearson_advantage": pearson(x, values["advantage"]),
            "pearson_row_return": pearson(x, row_return),
            "pearson_episode_mean_return": pearson(ep_mean, dataset.episode_returns[seen]),
        }
        if expert is not None and expert.any() and (~expert).any():
            entry["auroc_expert"] = auroc(x, expert)
        judged[name] = entry
    # IQL's AWR weights from the same critic (CORL's beta 3 and clip 100), per batch as IQL
    # trains on them: how many rows of a batch carry the policy's update
    awr = np.minimum(np.exp(3.0 * values["advantage"]), 100.0).reshape(-1, batch_size)
    ess = awr.sum(axis=1) ** 2 / (awr.shape[1] * (awr**2).sum(axis=1))
    judged["iql_awr_weights"] = {"batch_ess_median": float(np.median(ess))}
    if expert is not None and expert.any():
        share = (awr * expert.reshape(awr.shape)).sum() / awr.sum()
        judged["iql_awr_weights"]["expert_share"] = float(share)
    for tier in ("medium", "expert"):
        if tiers is not None and (tiers[rows] == tier).any():
            a = values["advantage"][tiers[rows] == tier]
            judged[f"advantage_{tier}"] = {"mean": float(a.mean()), "std": float(a.std())}
    raw, own = values["raw"], values["own"]
    judged["shared_component"] = {
        "pearson_raw_own": pearson(raw, own),
        "own_variance_over_raw": float(own.var() / max(raw.var(), 1e-30)),
        "raw_mean_over_std": float(raw.mean() / max(raw.std(), 1e-30)),
    }
    return judged


def study(
    critic_dir: str, policy_dir: str, batches: int = 100, seed: int | None = None
) -> dict[str, Any]:
    t0 = time.perf_counter()
    rows = per_row_signals(critic_dir, policy_dir, batches, seed)
    dataset = rows["dataset"]
    return {
        "critic_run": str(critic_dir),
        "policy_run": str(policy_dir),
        "dataset": dataset.info.name,
        "seed": rows["seed"],
        "rows": len(rows["rows"]),
        "eta": rows["eta"],
        "at_policy": {
            name: judge(rows[name], rows["rows"], dataset, rows["batch_size"])
            for name in ("bc", "init")
        },
        "seconds": time.perf_counter() - t0,
    }


def table(result: dict[str, Any]) -> str:
    """A markdown table of the study: one row per signal and policy."""
    head = (
        "| policy | signal | AUROC expert | r(local) | r(Q-V) | r(row return) | r(episode mean, return) |\n"
        "| --- | --- | --- | --- | --- | --- | --- |\n"
    )
    lines = []
    for policy, judged in result["at_policy"].items():
        for name in JUDGED:
            e = judged[name]
            cells = [e.get("auroc_expert"), e["pearson_local"], e["pearson_advantage"]]
            cells += [e["pearson_row_return"], e["pearson_episode_mean_return"]]
            shown = " | ".join("" if c is None else f"{c:.3f}" for c in cells)
            lines.append(f"| {policy} | {name} | {shown} |")
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--critic", required=True, help="an iql run directory")
    parser.add_argument("--policy", required=True, help="a bc run directory on the same data")
    parser.add_argument("--batches", type=int, default=100)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--name", required=True, help="results file: signal-study-NAME.json")
    args = parser.parse_args(argv)
    result = study(args.critic, args.policy, args.batches, args.seed)
    print(table(result))
    write_result(f"signal-study-{args.name}", result)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

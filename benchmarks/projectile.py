"""The projectile toy (paper, Appendix I and Figure 13d): BC vs IQL vs VACO and variants.

Each algorithm trains on the 2000-sample dataset for several seeds; each policy is then
tested at 100 evenly spaced heights. Reported per algorithm, as mean ± std over seeds:
the mean distance as a fraction of the analytic optimum, and the mean absolute angle error
against the optimal angle (degrees), which is more sensitive than the saturated distance.
For VACO runs, the learned weights' Pearson correlation with Q and with the advantage.

    python -m benchmarks.projectile --algos bc,iql,vaco --seeds 0,1,2 --steps 5000
    python -m benchmarks.projectile --algos vaco --tag noise0.3 --set noise_max=0.3

Writes benchmarks/results/projectile-<tag>.json (stamped with commit and machine).
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

import numpy as np

from benchmarks.common import write_result
from vaco.envs import projectile
from vaco.export import NumpyPolicy
from vaco.io import read_assignments
from vaco.loop.run import RunConfig
from vaco.loop.train import train


def policy_quality(policy_path: Path, heights: np.ndarray) -> tuple[float, float]:
    policy = NumpyPolicy.load(policy_path)
    action = policy(heights[:, None].astype(np.float32))[:, 0]
    angle = projectile.angle_from_action(action)
    fraction = (
        projectile.distance(heights, angle).mean() / projectile.optimal_distance(heights).mean()
    )
    error = np.degrees(np.abs(angle - projectile.optimal_angle(heights))).mean()
    return float(fraction), float(error)


def run_algo(
    algo: str,
    seeds: tuple[int, ...],
    steps: int,
    options: dict[str, str],
    workdir: Path,
    dataset: str = "projectile",
) -> dict:
    out = workdir / algo
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    result = train(
        RunConfig(
            algo=algo,
            dataset=dataset,
            seeds=seeds,
            steps=steps,
            eval_episodes=100,
            options=options,
            tensorboard=False,
        ),
        out,
        progress_bar=False,
    )
    wall = time.perf_counter() - t0
    heights = projectile.test_heights(100)
    quality = [policy_quality(out / f"policy_seed{s}.npz", heights) for s in seeds]
    fractions, errors = np.array([q[0] for q in quality]), np.array([q[1] for q in quality])
    row = {
        "algo": algo,
        "options": options,
        "fraction_of_optimum": fractions.tolist(),
        "fraction_mean": float(fractions.mean()),
        "fraction_std": float(fractions.std()),
        "angle_error_deg": errors.tolist(),
        "angle_error_mean": float(errors.mean()),
        "angle_error_std": float(errors.std()),
        "score_mean": result.score_mean,
        "wall_s": wall,
    }
    if algo.startswith("vaco"):
        from vaco.analysis.weights import study_run

        studies = [study_run(out, s) for s in seeds]
        row["pearson_weight_q"] = [s["pearson_weight_q"] for s in studies]
        row["pearson_weight_advantage"] = [s["pearson_weight_advantage"] for s in studies]
        row["weight_std"] = [s["weight_std"] for s in studies]
    return row


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--algos", default="bc,iql,vaco")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--tag", default="main")
    parser.add_argument(
        "--dataset", default="projectile", help="projectile or projectile-medium-expert"
    )
    parser.add_argument("--workdir", default="runs/projectile-bench")
    args = parser.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    options = read_assignments(args.set)
    rows = []
    for algo in args.algos.split(","):
        row = run_algo(
            algo, seeds, args.steps, options, Path(args.workdir) / args.tag, args.dataset
        )
        rows.append(row)
        extra = ""
        if "pearson_weight_advantage" in row:
            extra = f"  corr(w, A) {np.round(row['pearson_weight_advantage'], 2).tolist()}  corr(w, Q) {np.round(row['pearson_weight_q'], 2).tolist()}"
        print(
            f"{algo:<14} fraction {row['fraction_mean']:.4f} ± {row['fraction_std']:.4f}   "
            f"angle error {row['angle_error_mean']:.2f} ± {row['angle_error_std']:.2f} deg   "
            f"per seed {np.round(row['fraction_of_optimum'], 4).tolist()}{extra}   ({row['wall_s']:.0f} s)",
            flush=True,
        )
    report = {
        "seeds": list(seeds),
        "dataset": args.dataset,
        "steps_per_phase": args.steps,
        "options": options,
        "rows": rows,
    }
    write_result(f"projectile-{args.tag}", report)


if __name__ == "__main__":
    main()

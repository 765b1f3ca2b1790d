"""Does the meta network learn data quality? (paper, Appendices F and G)

Trains VACO on `projectile-medium-expert` (half optimal-angle launches, half launches 20
degrees too steep, so per-sample quality is known) and reports, per seed: the Pearson
correlation of the learned weight with the episode return (every episode is one launch, so
this is Appendix G's per-trajectory statistic), with Q (Appendix F), with the known quality
(distance as a fraction of the optimum at that height; unlike the return, it does not grow
with the launch height) and its rank correlation, and the share of the total weight that
falls on expert samples.

    python -m benchmarks.meta_weights --seeds 0,1,2 --steps 5000

Writes benchmarks/results/meta-weights-<tag>.json and a scatter plot per seed.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

from benchmarks.common import RESULTS, write_result
from vaco.analysis.weights import pearson, plot_study, spearman, study_run
from vaco.data import load_dataset
from vaco.envs import projectile
from vaco.io import read_assignments
from vaco.loop.run import RunConfig
from vaco.loop.train import train


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--algo", default="vaco")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--tag", default="main")
    parser.add_argument("--workdir", default="runs/meta-weights")
    args = parser.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    options = read_assignments(args.set)
    out = Path(args.workdir) / args.tag
    shutil.rmtree(out, ignore_errors=True)
    result = train(
        RunConfig(
            algo=args.algo,
            dataset="projectile-medium-expert",
            seeds=seeds,
            steps=args.steps,
            eval_episodes=100,
            options=options,
            tensorboard=False,
        ),
        out,
        progress_bar=False,
    )
    RESULTS.mkdir(exist_ok=True)  # the plots go there before the report
    data = load_dataset("projectile-medium-expert")
    quality = data.rewards / projectile.optimal_distance(data.observations[:, 0])
    rows = []
    for seed in seeds:
        study = study_run(out, seed)
        w = study["per_sample"]["weight"]
        expert = np.tile([True, True, False, False], len(w) // 4)
        row = {
            "seed": seed,
            "pearson_episode_weight_return": study["pearson_episode_weight_return"],
            "pearson_weight_q": study["pearson_weight_q"],
            "pearson_weight_expert_label": pearson(w, expert.astype(float)),
            "pearson_weight_quality": pearson(w, quality),
            "spearman_weight_quality": spearman(w, quality),
            "weight_share_expert": float(w[expert].sum() / w.sum()),
            "weight_mean_expert": float(w[expert].mean()),
            "weight_mean_medium": float(w[~expert].mean()),
            "score": result.per_seed[seed].final.score,
        }
        rows.append(row)
        plot_study(study, RESULTS / f"meta-weights-{args.tag}-seed{seed}.png")
        print(
            f"seed {seed}: corr(weight, return) {row['pearson_episode_weight_return']:+.3f}  "
            f"corr(weight, Q) {row['pearson_weight_q']:+.3f}  corr(weight, quality) {row['pearson_weight_quality']:+.3f}  "
            f"rank corr {row['spearman_weight_quality']:+.3f}  weight share on expert {row['weight_share_expert']:.3f}  "
            f"mean weight expert {row['weight_mean_expert']:.3f} vs medium {row['weight_mean_medium']:.3f}  "
            f"score {row['score']:.2f}",
            flush=True,
        )
    report = {
        "algo": args.algo,
        "options": options,
        "steps_per_phase": args.steps,
        "rows": rows,
    }
    write_result(f"meta-weights-{args.tag}", report)


if __name__ == "__main__":
    main()

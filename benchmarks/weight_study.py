"""Appendices F and G on a VACO run: do the learned weights rank the data's quality?

For each run directory given (a `vaco train` run of a VACO variant), at its final state:
Pearson(weight, Q) per transition, Pearson(episode mean weight, episode return) per episode,
and the share of the total weight that each behaviour tier's rows get (vaco's medium-expert
recordings name their parts). Over training: the per-tier shares logged as
``train/weight_share_TIER``. Plots: the two scatter plots (`vaco.analysis.weights.plot_study`)
and the shares over training.

    python -m benchmarks.weight_study runs/locomotion/Hopper-v5-medium-expert/vaco-seed0 \\
        --tag hopper-me-vaco

Writes benchmarks/results/weight-study-TAG.json and PNGs beside it.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, write_result
from vaco.analysis.weights import plot_study, study_run
from vaco.loop.logs import read_metrics
from vaco.provenance import stamp_figure


def shares_over_training(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    series: dict[str, list[tuple[int, float]]] = defaultdict(list)
    for row in read_metrics(run_dir / "metrics.jsonl"):
        for key, value in row.items():
            if key.startswith("train/weight_share_") and value is not None:
                series[key.removeprefix("train/weight_share_")].append((row["step"], value))
    return dict(series)


def plot_shares(series: dict[str, list[tuple[int, float]]], title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.8, 3.4))
    for tier, points in sorted(series.items()):
        steps, values = zip(*points, strict=True)
        ax.plot(steps, values, label=tier)
    ax.axhline(1.0 / max(len(series), 1), color="grey", lw=0.8, ls="--", label="no preference")
    ax.set_xlabel("update")
    ax.set_ylabel("share of total weight")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    stamp_figure(fig)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", help="VACO run directories")
    parser.add_argument("--tag", required=True)
    args = parser.parse_args(argv)
    report: dict[str, Any] = {"runs": []}
    for i, run in enumerate(args.runs):
        run_dir = Path(run)
        study = study_run(run_dir)
        stem = f"weight-study-{args.tag}-{i}"
        plot_study(study, RESULTS / f"{stem}-scatter.png")
        series = shares_over_training(run_dir)
        if series:
            plot_shares(
                series, f"{run_dir.parent.name}/{run_dir.name}", RESULTS / f"{stem}-shares.png"
            )
        entry = {
            k: study[k]
            for k in (
                "run",
                "seed",
                "transitions",
                "episodes",
                "pearson_weight_q",
                "pearson_weight_advantage",
                "pearson_weight_first_order_advantage",
                "pearson_episode_weight_return",
                "weight_share_by_tier",
                "row_share_by_tier",
                "weight_std",
            )
        }
        entry["shares_over_training"] = {
            t: pts[:: max(1, len(pts) // 20)] for t, pts in series.items()
        }
        report["runs"].append(entry)
        print(
            f"{run}: Pearson(w, Q) {entry['pearson_weight_q']:+.3f}, "
            f"Pearson(episode w, return) {entry['pearson_episode_weight_return']:+.3f}, "
            f"Pearson(w, first-order advantage) {entry['pearson_weight_first_order_advantage']:+.3f}, "
            f"shares {entry['weight_share_by_tier']}"
        )
    write_result(f"weight-study-{args.tag}", report)


if __name__ == "__main__":
    main()

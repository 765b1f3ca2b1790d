"""PNG learning curves from a run's metrics.jsonl (Agg backend, no display needed).

Panels: the evaluation score (or return) per seed; for VACO also the inner weighted-BC loss
and the outer Q-maximisation curve (paper, Appendix H) and the meta-weight spread.
"""

from __future__ import annotations

import os
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from vaco.io import atomic_write  # noqa: E402
from vaco.loop.logs import read_metrics  # noqa: E402
from vaco.provenance import stamp_figure  # noqa: E402

PANELS = [
    ("eval/score", "normalised score"),
    ("eval/return_mean", "evaluation return"),
    ("train/weighted_bc_loss", "inner loop: weighted BC loss"),
    ("train/outer_q", "outer loop: Q of pi_phi'(s + noise)"),
    ("train/weight_std", "meta-weight std per batch"),
    ("train/critic_loss", "critic loss"),
    ("train/bc_loss", "BC loss"),
    ("train/actor_loss", "actor loss"),
]


def plot_run(out: str | os.PathLike[str]) -> Path | None:
    out = Path(out)
    rows = read_metrics(out / "metrics.jsonl")
    series: dict[str, dict[int, list[tuple[int, float]]]] = defaultdict(lambda: defaultdict(list))
    for row in rows:
        for key, value in row.items():
            if "/" in key and value is not None:
                series[key][row["seed"]].append((row["step"], value))
    panels = [(k, t) for k, t in PANELS if k in series]
    if "eval/score" in series:
        panels = [p for p in panels if p[0] != "eval/return_mean"]
    if not panels:
        return None
    panel_width, height = 4.2, 3.4
    width = panel_width * len(panels)
    fig, axes = plt.subplots(1, len(panels), figsize=(width, height), squeeze=False)
    # fixed margins in inches (tick labels and title, the footer below): tight_layout drew
    # the figure once more to measure them, most of a run's plotting time
    fig.subplots_adjust(
        left=0.6 / width,
        right=1 - 0.15 / width,
        bottom=0.65 / height,
        top=1 - 0.3 / height,
        wspace=0.9 / panel_width,
    )
    for ax, (key, title) in zip(axes[0], panels, strict=True):
        for seed, points in sorted(series[key].items()):
            steps, values = zip(*points, strict=True)
            ax.plot(
                steps,
                values,
                label=f"seed {seed}",
                marker="o" if key.startswith("eval/") else None,
                ms=3,
            )
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("update")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    stamp_figure(fig, seeds=len({row["seed"] for row in rows}))
    try:
        return atomic_write(out / "curves.png", lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    finally:
        plt.close(fig)

"""Table 1 on recorded locomotion data: a resumable grid of algorithms x datasets x seeds.

Every cell is one `vaco train` run of one seed, in its own run directory, on its own core
(one single-threaded process per core, as `vaco train --parallel processes` does). When a
cell finishes, its stamped JSON goes to ``RESULTS/DATASET/LABEL-seedS.json`` and the table
``RESULTS/table.md`` is written again from every cell JSON there. Stop the grid at any time
and start it again with the same flags: finished cells are skipped and a killed cell resumes
from its own last checkpoint (`vaco train --resume`).

    vaco data record hopper-medium-expert-v5 --size 100000
    python -m benchmarks.locomotion --datasets datasets/Hopper-v5-medium-expert.hdf5 \\
        --algos bc,td3bc,iql,vaco,vaco-alg2 --seeds 0,1,2 --steps 30000

Variants of one algorithm: ``--algos vaco,vaco:bounded=meta_output=bounded;meta_adam_eps=1e-5``
runs VACO at its defaults and a variant labelled ``vaco:bounded`` with two fields overridden.
``--set FIELD=VALUE`` applies to every algorithm that has the field.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vaco.algos import ALGORITHMS
from vaco.algos.base import config_fields
from vaco.io import write_json, write_text
from vaco.logs import read_metrics
from vaco.parallel import SINGLE_THREAD_FLAGS
from vaco.provenance import stamp

DEFAULT_RESULTS = Path(__file__).resolve().parent / "results" / "locomotion"


@dataclass(frozen=True)
class Cell:
    dataset: str
    label: str
    """The algorithm's name, or ``name:variant``."""
    options: tuple[tuple[str, str], ...]
    seed: int

    @property
    def algo(self) -> str:
        return self.label.split(":")[0]

    @property
    def dataset_name(self) -> str:
        return Path(self.dataset).stem if self.dataset.endswith(".hdf5") else self.dataset

    def key(self) -> str:
        return f"{self.dataset_name}/{self.label.replace(':', '-')}-seed{self.seed}"


def parse_algos(text: str, common: dict[str, str]) -> list[tuple[str, tuple[tuple[str, str], ...]]]:
    """``name`` or ``name:variant=FIELD=V;FIELD=V`` entries, comma-separated."""
    out = []
    for entry in filter(None, (e.strip() for e in text.split(","))):
        label, _, spec = entry.partition("=")
        name = label.split(":")[0]
        if name not in ALGORITHMS:
            sys.exit(f"locomotion: unknown algorithm '{name}'; choose from {', '.join(ALGORITHMS)}")
        fields = {f[0] for f in config_fields(ALGORITHMS[name].config_cls)}
        options = {k: v for k, v in common.items() if k in fields}
        for item in filter(None, spec.split(";")):
            key, sep, value = item.partition("=")
            if not sep or key not in fields:
                sys.exit(f"locomotion: '{item}' in '{entry}' is not FIELD=VALUE of {name}")
            options[key] = value
        out.append((label, tuple(sorted(options.items()))))
    return out


def run_dir(out: Path, cell: Cell) -> Path:
    return out / cell.key()


def train_command(cell: Cell, args: argparse.Namespace, out: Path) -> list[str]:
    directory = run_dir(out, cell)
    base = [sys.executable, "-m", "vaco.cli", "train"]
    if (directory / "checkpoint.npz").exists():
        return [*base, "--resume", str(directory), "--quiet"]
    if directory.exists():  # killed before its first checkpoint: nothing to keep
        shutil.rmtree(directory)
    command = [
        *base,
        "--algo",
        cell.algo,
        "--dataset",
        cell.dataset,
        "--seeds",
        str(cell.seed),
        "--steps",
        str(args.steps),
        "--eval-every",
        str(args.eval_every),
        "--eval-episodes",
        str(args.eval_episodes),
        "--parallel",
        "vmap",
        "--no-tensorboard",
        "--quiet",
        "--out",
        str(directory),
    ]
    for key, value in cell.options:
        command += ["--set", f"{key}={value}"]
    return command


def pinned(command: list[str], core: int) -> list[str]:
    """``command`` run on one core: a tiny Python pins itself, then execs it (no fork hooks in
    this process, which has JAX's threads)."""
    if not hasattr(os, "sched_setaffinity"):
        return command
    pin = "import os, sys; os.sched_setaffinity(0, {%d}); os.execv(sys.argv[1], sys.argv[1:])"
    return [sys.executable, "-c", pin % core, *command]


def bilevel_summary(directory: Path) -> dict[str, Any]:
    """For VACO runs: the weights' effective sample size over the bi-level phase."""
    rows = [r for r in read_metrics(directory / "metrics.jsonl") if "train/weight_ess" in r]
    if not rows:
        return {}
    ess = np.array([r["train/weight_ess"] for r in rows], float)
    shares = {
        k.removeprefix("train/weight_share_"): v
        for k, v in rows[-1].items()
        if k.startswith("train/weight_share_") and v is not None
    }
    return {
        "final_weight_share_by_tier": shares,
        "weight_ess_min": float(np.nanmin(ess)),
        "weight_ess_final": float(ess[-1]),
        "weight_max_peak": float(np.nanmax([r["train/weight_max"] for r in rows])),
        "hypergrad_rms_over_eps_median": float(
            np.nanmedian([r["train/hypergrad_rms_over_eps"] for r in rows])
        ),
    }


def record_cell(cell: Cell, directory: Path, results: Path, args: argparse.Namespace) -> Path:
    result = json.loads((directory / "result.json").read_text(encoding="utf-8"))
    stored = yaml.safe_load((directory / "config.yaml").read_text(encoding="utf-8"))
    seed = result["per_seed"][str(cell.seed)]
    evals = [
        {"step": r["step"], "score": r["eval/score"]}
        for r in read_metrics(directory / "metrics.jsonl")
        if "eval/score" in r
    ]
    report = {
        **stamp(),
        "dataset": cell.dataset_name,
        "label": cell.label,
        "algo": cell.algo,
        "options": dict(cell.options),
        "config": stored["algorithm"],
        "seed": cell.seed,
        "budget": {
            "steps_per_phase": result["steps_per_phase"],
            "eval_every": args.eval_every,
            "eval_episodes": args.eval_episodes,
        },
        "final_score": seed["final"]["score"],
        "best_score": seed["best"]["score"],
        "evals": evals,
        "wall_time_s": result["wall_time_s"],
        "updates_per_s": result["updates_per_s_per_seed"],
        "run_commit": result["commit"],
        **bilevel_summary(directory),
    }
    path = results / f"{cell.key()}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json(path, report)
    return path


def mean_std(values: list[float]) -> str:
    return f"{np.mean(values):.1f} ± {np.std(values):.1f}" if values else ""


def last_mean(cell: dict[str, Any], k: int = 3) -> float:
    """The mean of a cell's last ``k`` evaluations: less of a lottery than the final one on
    Hopper, where one evaluation of 10 episodes can swing from falling to running."""
    return float(np.mean([e["score"] for e in cell["evals"][-k:]]))


def write_table(results: Path) -> Path:
    """Table 1's layout: a row per dataset, a column per algorithm, final (best) score; then
    the same layout for the mean of the last three evaluations."""
    cells = [json.loads(p.read_text()) for p in sorted(results.glob("*/*.json"))]
    datasets = sorted({c["dataset"] for c in cells})
    labels = list(dict.fromkeys(c["label"] for c in sorted(cells, key=lambda c: c["label"])))
    by: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for c in cells:
        by.setdefault((c["dataset"], c["label"]), []).append(c)
    lines = [
        "# Table 1 on recorded data (generated by `python -m benchmarks.locomotion`)",
        "",
        "Normalised score, mean ± std over seeds (ddof 0): final evaluation, and in brackets "
        "the best evaluation during training. `n` is the number of seeds.",
        "",
    ]

    def table(value: Any, brackets: Any) -> list[str]:
        rows = [
            "| dataset | " + " | ".join(labels) + " |",
            "| --- | " + " | ".join("---" for _ in labels) + " |",
        ]
        totals: dict[str, list[float]] = {label: [] for label in labels}
        for ds in datasets:
            row = [ds]
            for label in labels:
                group = by.get((ds, label), [])
                if not group:
                    row.append("")
                    continue
                values = [value(c) for c in group]
                totals[label].append(float(np.mean(values)))
                extra = f" ({mean_std([brackets(c) for c in group])})" if brackets else ""
                row.append(f"{mean_std(values)}{extra} n={len(values)}")
            rows.append("| " + " | ".join(row) + " |")
        rows.append(
            "| mean over datasets | "
            + " | ".join(
                f"{np.mean(totals[lb]):.1f}" if len(totals[lb]) == len(datasets) else ""
                for lb in labels
            )
            + " |"
        )
        return rows

    lines += table(lambda c: c["final_score"], lambda c: c["best_score"])
    lines += [
        "",
        "Mean of each seed's last three evaluations, then mean ± std over seeds:",
        "",
        *table(last_mean, None),
    ]
    budgets = sorted({json.dumps(c["budget"], sort_keys=True) for c in cells})
    commits = sorted({c["run_commit"] for c in cells})
    machines = sorted({c["machine"] for c in cells})
    lines += [
        "",
        f"Budget: {'; '.join(budgets)}.",
        f"Commits: {', '.join(commits)}. Machines: {', '.join(machines)}.",
    ]
    vaco_rows = [c for c in cells if "weight_ess_min" in c]
    if vaco_rows:
        lines += [
            "",
            "VACO's meta weights over the bi-level phase (effective sample size as a fraction "
            "of the batch; 1 is uniform):",
            "",
            "| dataset | variant | seed | lowest ESS | final ESS | peak max weight | final expert "
            "weight share | final score |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for c in sorted(vaco_rows, key=lambda c: (c["dataset"], c["label"], c["seed"])):
            lines.append(
                f"| {c['dataset']} | {c['label']} | {c['seed']} | {c['weight_ess_min']:.3f} | "
                f"{c['weight_ess_final']:.3f} | {c['weight_max_peak']:.1f} | "
                f"{c.get('final_weight_share_by_tier', {}).get('expert', float('nan')):.3f} | "
                f"{c['final_score']:.1f} |"
            )
    path = results / "table.md"
    write_text(path, "\n".join(lines) + "\n")
    return path


def run_grid(cells: list[Cell], args: argparse.Namespace) -> None:
    out, results = Path(args.out), Path(args.results)
    for cell in cells:  # trained, but the grid stopped before recording it
        if (
            not (results / f"{cell.key()}.json").exists()
            and (run_dir(out, cell) / "result.json").exists()
        ):
            record_cell(cell, run_dir(out, cell), results, args)
    todo = [c for c in cells if not (results / f"{c.key()}.json").exists()]
    print(f"{len(cells) - len(todo)} of {len(cells)} cells done; running {len(todo)}", flush=True)
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else [0]
    cores = cores[: args.workers or len(cores)]
    env = {**os.environ, "XLA_FLAGS": SINGLE_THREAD_FLAGS}
    free, running = list(cores), {}
    start = time.time()
    done = 0
    while todo or running:
        while todo and free:
            cell, core = todo.pop(0), free.pop(0)
            run_dir(out, cell).parent.mkdir(parents=True, exist_ok=True)
            log = (out / f"{cell.key()}.log").open("a")
            proc = subprocess.Popen(
                pinned(train_command(cell, args, out), core),
                env=env,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
            running[proc] = (cell, core, log)
        time.sleep(2)
        for proc in [p for p in running if p.poll() is not None]:
            cell, core, log = running.pop(proc)
            log.close()
            free.append(core)
            done += 1
            if proc.returncode != 0:
                print(f"FAILED {cell.key()} (exit {proc.returncode}); see its .log", flush=True)
                continue
            path = record_cell(cell, run_dir(out, cell), results, args)
            score = json.loads(path.read_text())["final_score"]
            elapsed = time.time() - start
            print(
                f"[{done}/{done + len(todo) + len(running)}] {cell.key()}: final {score:.1f} "
                f"({elapsed / 60:.1f} min so far)",
                flush=True,
            )
            write_table(results)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--datasets", required=True, help="comma-separated dataset SPECs")
    parser.add_argument("--algos", default="bc,td3bc,iql,vaco,vaco-alg2")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--steps", type=int, default=30000, help="updates per phase")
    parser.add_argument("--eval-every", type=int, default=10000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--out", default="runs/locomotion", help="where the run directories go")
    parser.add_argument("--results", default=str(DEFAULT_RESULTS))
    parser.add_argument("--workers", type=int, default=0, help="parallel cells (default: cores)")
    parser.add_argument("--table-only", action="store_true", help="rewrite table.md and stop")
    parser.add_argument(
        "--refresh",
        action="store_true",
        help="record every finished cell again from its run directory (after the summary "
        "changed), then rewrite table.md",
    )
    args = parser.parse_args(argv)
    results = Path(args.results)
    if args.table_only:
        print(write_table(results))
        return
    common = dict(item.split("=", 1) for item in args.set)
    algos = parse_algos(args.algos, common)
    seeds = [int(s) for s in args.seeds.split(",")]
    # seed-major order, so an interrupted grid has every algorithm at the first seeds
    cells = [
        Cell(ds, label, options, seed)
        for seed in seeds
        for ds in args.datasets.split(",")
        for label, options in algos
    ]
    if args.refresh:
        for cell in cells:
            if (run_dir(Path(args.out), cell) / "result.json").exists():
                record_cell(cell, run_dir(Path(args.out), cell), results, args)
        print(write_table(results))
        return
    run_grid(cells, args)
    print(write_table(results))


if __name__ == "__main__":
    main()

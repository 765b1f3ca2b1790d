"""`vaco report RUNS_DIR`: the paper's tables and figures from run outputs, never typed.

Every run directory under RUNS_DIR (a sweep's cells, or `vaco train` runs) is read back
from its result.json and metrics.jsonl. Runs are grouped by dataset and algorithm label
(a sweep cell's label, else the algorithm), and each seed counts once. The report holds:

- Tables 1, 2, 4 and 5: mean ± std over seeds (ddof 0) of the final and the best normalised
  score per dataset and algorithm, with the average and the average without expert data;
  beside them, in their own columns, the paper's published number for the same task and
  method (`vaco/paper_scores.yaml`, cited) and our final minus it;
- Figures 3 and 4: the percent difference of each heuristic weighting and each ablation
  against full VACO, per dataset;
- Appendices F and G: weight against Q and per-episode mean weight against return for every
  VACO run on mixed-quality data, with the Pearson coefficients;
- Appendix H: the inner- and outer-loop curves of the VACO runs;
- Appendix B: training time per algorithm for the same number of updates.

Every file is stamped with the runs' commits and machines, the number of seeds and the budget.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import re
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vaco.data.scores import env_family
from vaco.data.vd4rl import DMC_DOMAINS, is_dmc_task
from vaco.errors import VacoError
from vaco.io import atomic_write, mean_std, write_text
from vaco.loop.logs import read_metrics
from vaco.provenance import stamp, stamp_figure
from vaco.results import RunResult

PAPER_SCORES = Path(__file__).resolve().parents[1] / "paper_scores.yaml"
PAPER_ROWS = {"bc": "BC", "td3bc": "TD3+BC", "iql": "IQL", "cql": "CQL", "vaco": "VACO"}
"""Our algorithm labels and the paper's method names."""
PIXEL_PAPER_ROWS = {**PAPER_ROWS, "td3bc": "DrQ+BC"}
"""The same on V-D4RL (Table 6), where TD3+BC on pixels is DrQ+BC."""
_VD4RL = re.compile(r"(?:^|/)(?P<task>[a-z]+_[a-z_]+)/(?P<tier>[a-z_]+)(?:/\d+px)?/?$")
TIERS = (
    "medium-replay",
    "medium-expert",
    "full-replay",
    "umaze-diverse",
    "medium-play",
    "medium-diverse",
    "large-play",
    "large-diverse",
    "umaze",
    "medium",
    "expert",
    "random",
    "human",
    "cloned",
    "complete",
    "partial",
    "mixed",
)
_VD4RL_FLAT = re.compile(
    r"(?:^|_)(?P<task>(?:"
    + "|".join(sorted(DMC_DOMAINS, key=len, reverse=True))
    + r")_[a-z]+)_(?P<tier>"
    + "|".join(t.replace("-", "_") for t in TIERS)
    + r")_\d+px$"
)
"""A V-D4RL folder as a sweep names its cells (``datasets_vd4rl_walker_walk_medium_84px``);
its tier is one of `TIERS`, with underscores."""
HEURISTICS = ("bc-value", "bc-awr")
ABLATIONS = ("vaco-no-q", "vaco-no-state", "vaco-no-noise", "vaco-alg2")
MIXED_TIERS = ("medium-replay", "medium-expert", "full-replay", "mixed", "cloned")


def task_name(dataset: str) -> str | None:
    """D4RL's task name (``hopper-medium-replay``) of a dataset name such as
    ``Hopper-v5-medium-replay``, ``hopper_medium_replay-v2`` or ``D4RL/door/human-v2``; a
    V-D4RL folder ``.../walker_walk/medium/84px`` (or a sweep's cell name for it,
    ``datasets_vd4rl_walker_walk_medium_84px``) gives ``walker-walk-medium``."""
    vd4rl = _VD4RL.search(dataset) or _VD4RL_FLAT.search(dataset)
    if vd4rl and is_dmc_task(vd4rl["task"]):
        return f"{vd4rl['task']}-{vd4rl['tier']}".replace("_", "-")
    family = env_family(dataset)
    if family is None:
        return None
    text = re.sub(r"[_/ ]+", "-", dataset.lower())
    text = re.sub(r"-?v\d+(?=-|$)", "", text)
    for tier in TIERS:
        if re.search(rf"(^|-){re.escape(tier)}($|-)", text.replace(family, "", 1)):
            return f"{family}-{tier}" if family != "antmaze" else f"antmaze-{tier}"
    return None


@dataclass
class Group:
    """The seeds of one algorithm label on one dataset."""

    dataset: str
    label: str
    algo: str
    finals: list[float] = field(default_factory=list)
    bests: list[float] = field(default_factory=list)
    last3s: list[float] = field(default_factory=list)
    """Each seed's mean score over its last three evaluations (runs that record it)."""
    successes: list[float] = field(default_factory=list)
    """Each seed's final success rate, where the domain has one."""
    options: dict[str, Any] = field(default_factory=dict)
    """The algorithm fields the runs set away from their defaults (the sweep's options)."""
    path: dict[str, Any] = field(default_factory=dict)
    """VACO's `PATH_FIELDS` as the runs ran them: the paper's path or a named departure."""
    runs: list[Path] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    source: str | None = None
    pixels: bool = False
    """Whether the runs learn from frames (their dataset summary has an ``obs_shape``)."""
    standardised: set[bool] = field(default_factory=set)
    """Whether the runs standardised states (``normalize_states`` as they ran)."""
    budget: dict[str, Any] = field(default_factory=dict)
    train_time: list[float] = field(default_factory=list)
    updates: list[int] = field(default_factory=list)
    stamps: set[tuple[str, str]] = field(default_factory=set)
    references: list[list[float] | None] = field(default_factory=list)
    """Each run's reference scores (result.json), in the order of ``runs``."""
    simulators: set[tuple[str, str, str]] = field(default_factory=set)
    """(package, version the data were recorded with, version a run evaluated with), for
    each simulator package whose two versions differ."""
    rank: int | None = None
    """The column's place when the report was asked for chosen columns (``--columns``)."""
    origin: str | None = None
    """The run directory a borrowed column came from (``--add DIR:LABEL``)."""


def collect(root: Path) -> dict[tuple[str, str], Group]:
    """Every finished run under ``root``, grouped by (dataset, label)."""
    groups: dict[tuple[str, str], Group] = {}
    for result_path in sorted(root.rglob("result.json")):
        run = result_path.parent
        if "workers" in run.parts:
            continue
        result = RunResult.read(result_path)
        stored = yaml.safe_load((run / "config.yaml").read_text(encoding="utf-8"))
        cell_file = run / "cell.yaml"
        cell = yaml.safe_load(cell_file.read_text(encoding="utf-8")) if cell_file.exists() else {}
        dataset_json = json.loads((run / "dataset.json").read_text(encoding="utf-8"))
        name = cell.get("dataset_name") or Path(result.dataset).stem
        label = cell.get("label") or result.algo
        group = groups.setdefault((name, label), Group(name, label, result.algo))
        group.source = dataset_json["dataset"].get("source")
        group.pixels = "obs_shape" in dataset_json["dataset"]
        run_cfg = stored["run"]
        group.options = dict(run_cfg.get("options") or {})
        algorithm = stored.get("algorithm") or {}
        group.path = {k: algorithm[k] for k in PATH_FIELDS if k in algorithm}
        if "normalize_states" in algorithm and not group.pixels:
            group.standardised.add(bool(algorithm["normalize_states"]))
        group.budget = {
            "steps_per_phase": result.steps_per_phase,
            "eval_every": run_cfg.get("eval_every"),
            "eval_episodes": result.eval_episodes or run_cfg.get("eval_episodes"),
            "final_eval_episodes": result.final_eval_episodes,
        }
        for seed, entry in result.per_seed.items():
            if entry.final.score is None or entry.best.score is None or seed in group.seeds:
                continue
            group.seeds.append(seed)
            group.finals.append(entry.final.score)
            group.bests.append(entry.best.score)
            if entry.last3 is not None and entry.last3.score is not None:
                group.last3s.append(entry.last3.score)
            if entry.final.success is not None:
                group.successes.append(entry.final.success)
        group.runs.append(run)
        group.references.append(result.reference_scores)
        group.train_time.append((result.train_time_s or 0.0) / max(len(result.seeds), 1))
        group.updates.append(result.updates or 0)
        group.stamps.add((result.commit or "unknown", result.machine or "unknown"))
        recorded = dataset_json["dataset"].get("recorded_with", {})
        evaluated = result.evaluated_with
        for package in sorted(set(recorded) & set(evaluated)):
            if recorded[package] != evaluated[package]:
                group.simulators.add((package, recorded[package], evaluated[package]))
    if not groups:
        raise VacoError(f"{root}: no finished runs (result.json) below it; run a sweep first")
    return groups


def borrowed_groups(specs: list[str]) -> dict[tuple[str, str], Group]:
    """``--add DIR:LABEL[,LABEL...]``: those labels' runs from another run directory, such as
    a column that another grid already ran at the same protocol."""
    borrowed: dict[tuple[str, str], Group] = {}
    for spec in specs:
        directory, sep, names = spec.rpartition(":")
        if not sep or not directory or not names:
            raise VacoError(
                f"--add {spec!r}: expected DIR:LABEL[,LABEL...], for example "
                "benchmarks/results/table1-rebuilt:td3bc"
            )
        found = collect(Path(directory))
        for label in names.split(","):
            picked = {key: g for key, g in found.items() if key[1] == label}
            if not picked:
                have = ", ".join(sorted({lab for _, lab in found}))
                raise VacoError(
                    f"--add {spec!r}: no runs labelled {label!r} under {directory} (its labels: {have})"
                )
            for key, group in picked.items():
                if key in borrowed:
                    raise VacoError(f"--add: column {label!r} is borrowed twice; name it once")
                group.origin = Path(directory).name
                borrowed[key] = group
    return borrowed


def chosen_columns(
    groups: dict[tuple[str, str], Group],
    borrowed: dict[tuple[str, str], Group],
    columns: list[str],
    root: Path,
) -> dict[tuple[str, str], Group]:
    """The root's groups with the borrowed ones, kept to ``columns`` in that order (every
    column when it is empty). A label that both hold is refused: which runs it means would
    be a guess."""
    own = {lab for _, lab in groups if not columns or lab in columns}
    clash = sorted(own & {lab for _, lab in borrowed})
    if clash:
        raise VacoError(
            f"column {clash[0]!r} is both under {root} and borrowed with --add; "
            "leave it out of --columns or of --add"
        )
    merged = {**groups, **borrowed}
    if not columns:
        return merged
    found = {lab for _, lab in merged}
    missing = [lab for lab in columns if lab not in found]
    if missing:
        have = ", ".join(sorted(found))
        raise VacoError(f"--columns: no runs labelled {missing[0]!r} (the labels found: {have})")
    kept = {key: g for key, g in merged.items() if key[1] in columns}
    for g in kept.values():
        g.rank = columns.index(g.label)
    return kept


def borrowed_lines(groups: dict[tuple[str, str], Group]) -> list[str]:
    """Which columns came from other run directories (``--add``)."""
    origins = sorted({(g.label, g.origin) for g in groups.values() if g.origin})
    if not origins:
        return []
    return [
        "- Columns borrowed from other run directories: "
        + ", ".join(f"{label} (`{origin}/`)" for label, origin in origins)
    ]


def simulator_lines(groups: dict[tuple[str, str], Group]) -> list[str]:
    """One line per dataset whose runs evaluated under other simulator versions than its
    data were recorded with (an environment's dynamics can change between versions)."""
    by_dataset: dict[str, set[tuple[str, str, str]]] = {}
    for g in groups.values():
        by_dataset.setdefault(g.dataset, set()).update(g.simulators)
    return [
        f"- {name}: recorded with "
        + ", ".join(f"{p} {rec}" for p, rec, _ in sorted(diff))
        + ", evaluated with "
        + ", ".join(f"{p} {ev}" for p, _, ev in sorted(diff))
        for name, diff in sorted(by_dataset.items())
        if diff
    ]


@functools.cache
def paper_scores() -> dict[tuple[str, str], dict[str, Any]]:
    """The cited numbers by (task, paper row), read once."""
    data = yaml.safe_load(PAPER_SCORES.read_text(encoding="utf-8"))
    return {(e["task"], e["row"]): e for e in data["scores"]}


def pm(values: list[float]) -> str:
    return mean_std(float(np.mean(values)), float(np.std(values))) if values else "-"


def is_pixel_task(task: str | None) -> bool:
    """Whether the paper cites ``task`` in its V-D4RL table (Table 6)."""
    return any(e["table"] == 6 for (t, _), e in paper_scores().items() if t == task)


def is_expert(task: str | None, dataset: str) -> bool:
    return (task or dataset).endswith("-expert") and not (task or dataset).endswith("medium-expert")


PAPER_TABLES = {
    1: "Table 1: locomotion",
    2: "Table 2: AntMaze",
    4: "Table 4: Adroit",
    5: "Table 5: Kitchen",
    6: "Table 6: V-D4RL, from pixels",
}


def paper_table(dataset: str) -> int | None:
    """The paper table whose tasks include ``dataset``'s."""
    task = task_name(dataset)
    tables = {e["table"] for (t, _), e in paper_scores().items() if t == task}
    return min(tables) if tables else None


def datasets_by_table(groups: dict[tuple[str, str], Group]) -> list[tuple[int | None, list[str]]]:
    """The groups' datasets, sorted, under their paper table, in table order (None last)."""
    by_table: dict[int | None, list[str]] = defaultdict(list)
    for dataset in sorted({d for d, _ in groups}):
        by_table[paper_table(dataset)].append(dataset)
    return sorted(by_table.items(), key=lambda item: (item[0] is None, item[0] or 0))


def score_tables(groups: dict[tuple[str, str], Group]) -> tuple[list[str], list[dict[str, Any]]]:
    """One score table per paper table (datasets of no paper table last), and the CSV rows."""
    lines: list[str] = []
    rows: list[dict[str, Any]] = []
    for table, datasets in datasets_by_table(groups):
        title = PAPER_TABLES.get(table, "") if table else "Datasets outside the paper's tables"
        part, part_rows = score_table(groups, datasets)
        lines += [f"### {title}", "", *part, ""]
        rows += part_rows
    return lines, rows


def score_table(
    groups: dict[tuple[str, str], Group], datasets: list[str]
) -> tuple[list[str], list[dict[str, Any]]]:
    """Markdown lines of the tables of ``datasets`` and their CSV rows. As the paper lays
    them out: datasets in rows and methods in columns, final mean ± std over seeds, with a
    success-rate column per method where the domain has one; then the same for each seed's
    mean of its last three evaluations; then ours against the paper's cited numbers."""
    paper = paper_scores()
    labels = _ordered((lab for d, lab in groups if d in datasets), groups)
    present = {lab: [groups[(d, lab)] for d in datasets if (d, lab) in groups] for lab in labels}
    success = [lab for lab in labels if any(g.successes for g in present[lab])]

    def cited(dataset: str, lab: str) -> dict[str, Any] | None:
        task = task_name(dataset)
        rows = PIXEL_PAPER_ROWS if is_pixel_task(task) else PAPER_ROWS
        return paper.get((task, rows.get(lab, ""))) if task else None

    def layout(values: Any, with_success: bool) -> list[str]:
        header = ["dataset", *labels, *(f"{lab} success" for lab in success if with_success)]
        out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        means: dict[str, list[tuple[str, float]]] = defaultdict(list)
        for dataset in datasets:
            task = task_name(dataset)
            cells = [dataset + (f" ({task})" if task else "")]
            for lab in labels:
                g = groups.get((dataset, lab))
                vals = values(g) if g else []
                cells.append(_with_n(vals))
                if vals:
                    means[lab].append((dataset, float(np.mean(vals))))
            if with_success:
                for lab in success:
                    g = groups.get((dataset, lab))
                    cells.append(pm([100 * v for v in g.successes]) if g else "-")
            out.append("| " + " | ".join(cells) + " |")
        out += _average_rows(datasets, labels, means, len(header) - 1 - len(labels))
        return out

    lines = layout(lambda g: g.finals, True)
    if any(g.last3s for gs in present.values() for g in gs):
        lines += ["", "Mean of each seed's last three evaluations, then mean ± std over seeds:", ""]
        lines += layout(lambda g: g.last3s, False)
    compared = [lab for lab in labels if lab in PAPER_ROWS]
    if compared and any(cited(d, lab) for d in datasets for lab in compared):
        header = ["dataset"]
        for lab in compared:
            header += [f"{lab} ours", f"{lab} paper (cited)", f"{lab} Δ"]
        lines += ["", "Ours (final) against the paper's published numbers:", ""]
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for dataset in datasets:
            cells = [dataset]
            for lab in compared:
                g, c = groups.get((dataset, lab)), cited(dataset, lab)
                finals = g.finals if g else []
                shown = (
                    "-"
                    if c is None
                    else f"{c['score']:.1f}"
                    + (f" ± {c['std']:.1f}" if "std" in c else "")
                    + f" (T{c['table']})"
                )
                diff = f"{np.mean(finals) - c['score']:+.1f}" if finals and c else "-"
                cells += [pm(finals), shown, diff]
            lines.append("| " + " | ".join(cells) + " |")
    rows: list[dict[str, Any]] = []
    for dataset in datasets:
        for lab in labels:
            g = groups.get((dataset, lab))
            if not g or not g.finals:
                continue
            c = cited(dataset, lab)
            rows.append(
                {
                    "dataset": dataset,
                    "task": task_name(dataset),
                    "algorithm": lab,
                    "seeds": len(g.finals),
                    "final_mean": float(np.mean(g.finals)),
                    "final_std": float(np.std(g.finals)),
                    "best_mean": float(np.mean(g.bests)),
                    "best_std": float(np.std(g.bests)),
                    "last3_mean": float(np.mean(g.last3s)) if g.last3s else None,
                    "last3_std": float(np.std(g.last3s)) if g.last3s else None,
                    "success_mean": float(np.mean(g.successes)) if g.successes else None,
                    "paper": c["score"] if c else None,
                    "paper_table": c["table"] if c else None,
                    "final_minus_paper": float(np.mean(g.finals)) - c["score"] if c else None,
                    "run_commits": " ".join(sorted({s for s, _ in g.stamps})),
                    "machines": " ".join(sorted({m for _, m in g.stamps})),
                    "budget": json.dumps(g.budget, sort_keys=True),
                }
            )
    return lines, rows


def _average_rows(
    datasets: list[str],
    labels: list[str],
    means: dict[str, list[tuple[str, float]]],
    blanks: int,
) -> list[str]:
    """The average over datasets, where every dataset has runs, and the average without
    expert data where the table has some (else the two rows would be the same)."""
    out = []
    rows: list[tuple[str, Callable[[str], bool]]] = [("average", lambda d: True)]
    if any(is_expert(task_name(d), d) for d in datasets):
        rows.append(("average without expert", lambda d: not is_expert(task_name(d), d)))
    for title, keep in rows:
        cells = [f"**{title}**"]
        for lab in labels:
            kept = [m for m in means[lab] if keep(m[0])]
            complete = len(kept) == len([d for d in datasets if keep(d)])
            cells.append(f"{np.mean([m[1] for m in kept]):.1f}" if kept and complete else "-")
        out.append("| " + " | ".join(cells + [""] * blanks) + " |")
    return out


Stat = tuple[float, float | None]
"""A difference of means and its standard error over seeds (None with fewer than two)."""


def _difference(a: list[float], b: list[float]) -> Stat | None:
    """Mean of ``a`` minus mean of ``b``, with ``sqrt(s_a^2 / n_a + s_b^2 / n_b)`` (ddof 1)."""
    if not a or not b:
        return None
    diff = float(np.mean(a) - np.mean(b))
    if min(len(a), len(b)) < 2:
        return diff, None
    return diff, float(np.sqrt(np.var(a, ddof=1) / len(a) + np.var(b, ddof=1) / len(b)))


def _verdict(stat: Stat | None) -> str:
    """The three table cells of one measure: difference, twice its s.e., decided."""
    if stat is None:
        return "- | |"
    diff, se = stat
    if se is None:
        return f"{diff:+.1f} | | n < 2"
    return f"{diff:+.1f} | {2 * se:.1f} | {'yes' if abs(diff) > 2 * se else 'no'}"


def _average(found: list[Stat | None]) -> Stat | None:
    """The mean of per-dataset differences, whose standard error is ``sqrt(sum_d se_d^2) / D``
    (the datasets' seeds are independent runs); None unless every dataset has a standard error."""
    known = [(diff, se) for diff, se in (s for s in found if s is not None) if se is not None]
    if len(known) < len(found):
        return None
    diffs, ses = zip(*known, strict=True)
    return float(np.mean(diffs)), float(np.sqrt(np.sum(np.square(ses)))) / len(found)


def decided_pairs(groups: dict[tuple[str, str], Group]) -> list[str]:
    """For every dataset and pair of methods: the difference of their mean final scores and
    twice its standard error over seeds, and the same for their last-3 means (the mean of each
    seed's last three evaluations). A pair is decided on a measure when the difference exceeds
    that; with fewer than two seeds it cannot be. Then the same for the average over each paper
    table's datasets, where both methods have two seeds or more on every one."""
    lines = [
        "Difference of mean scores, and twice its standard error over seeds (ddof 1); "
        "`decided` when the difference is larger than that, so the seeds alone would not "
        "explain it. It is given for the final score and for the last-3 mean: where the two "
        "disagree, a method's score is still moving at the budget, and the budget, not the "
        "method, decides the order. An **average** row compares the means over a table's "
        "datasets (the score table's average row), with the standard error of that mean.",
        "",
        "| dataset | pair | final: difference | 2 x s.e. | decided "
        "| last-3: difference | 2 x s.e. | decided |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def row(name: str, a: str, b: str, final: Stat | None, last3: Stat | None) -> str:
        return f"| {name} | {a} - {b} | {_verdict(final)} | {_verdict(last3)} |"

    stats: dict[tuple[str, str, str], tuple[Stat | None, Stat | None]] = {}
    for dataset in sorted({d for d, _ in groups}):
        labels = _ordered((lab for d, lab in groups if d == dataset), groups)
        for i, a in enumerate(labels):
            for b in labels[i + 1 :]:
                ga, gb = groups[(dataset, a)], groups[(dataset, b)]
                final = _difference(ga.finals, gb.finals)
                if final is None:
                    continue
                stats[(dataset, a, b)] = (final, _difference(ga.last3s, gb.last3s))
                lines.append(row(dataset, a, b, *stats[(dataset, a, b)]))
    place = {lab: i for i, lab in enumerate(_ordered((lab for _, lab in groups), groups))}
    for table, members in datasets_by_table(groups):
        if len(members) < 2:
            continue
        name = f"**average** ({PAPER_TABLES[table].split(':')[0] if table else 'other datasets'})"
        for a, b in sorted({(a, b) for _, a, b in stats}, key=lambda p: (place[p[0]], place[p[1]])):
            found = [stats.get((d, a, b), (None, None)) for d in members]
            final = _average([f for f, _ in found])
            if final is None:
                continue
            lines.append(row(name, a, b, final, _average([last for _, last in found])))
    return lines


def _with_n(values: list[float]) -> str:
    return f"{pm(values)} (n={len(values)})" if values else "-"


def _label_order(label: str) -> tuple[int, str]:
    order = ["bc", "td3", "td3bc", "cql", "iql", "bc-value", "bc-awr", "vaco"]
    return (order.index(label) if label in order else len(order), label)


def _ordered(labels: Any, groups: dict[tuple[str, str], Group]) -> list[str]:
    """``labels`` in column order: as ``--columns`` listed them, else the paper's
    algorithms first and the rest by name."""
    ranks = {g.label: g.rank for g in groups.values() if g.rank is not None}
    return sorted(set(labels), key=lambda lab: (ranks.get(lab, len(ranks)), *_label_order(lab)))


def percent_difference_figure(
    groups: dict[tuple[str, str], Group],
    labels: tuple[str, ...],
    title: str,
    path: Path,
    extra: dict[str, Any],
) -> list[str]:
    """Figures 3 and 4: ``100 * (score(label) - score(vaco)) / |score(vaco)|`` per dataset."""
    datasets = sorted({d for d, lab in groups if lab == "vaco"})
    present = [lab for lab in labels if any((d, lab) in groups for d in datasets)]
    if not present:
        return [f"No runs of {', '.join(labels)} beside full VACO; nothing to compare."]
    lines = ["| dataset | " + " | ".join(present) + " |", "|" + "---|" * (len(present) + 1)]
    values: dict[str, list[float]] = defaultdict(list)
    for d in datasets:
        ref = float(np.mean(groups[(d, "vaco")].finals))
        row = []
        for lab in present:
            g = groups.get((d, lab))
            pct = (
                100 * (np.mean(g.finals) - ref) / max(abs(ref), 1e-8) if g and g.finals else np.nan
            )
            values[lab].append(float(pct))
            row.append("-" if np.isnan(pct) else f"{pct:+.1f}%")
        lines.append(f"| {d} | " + " | ".join(row) + " |")
    _bar_figure(datasets, values, title, path, extra)
    lines.append(f"\n![{title}]({path.name})")
    return lines


def _figure() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path, extra: dict[str, Any]) -> None:
    plt = _figure()
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    stamp_figure(fig, **extra)
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    finally:
        plt.close(fig)


def _bar_figure(
    datasets: list[str],
    values: dict[str, list[float]],
    title: str,
    path: Path,
    extra: dict[str, Any],
) -> None:
    plt = _figure()
    fig, ax = plt.subplots(figsize=(max(5.0, 1.4 * len(datasets) + 2), 3.6))
    width = 0.8 / max(len(values), 1)
    x = np.arange(len(datasets))
    for i, (lab, vals) in enumerate(values.items()):
        ax.bar(x + i * width, vals, width, label=lab)
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xticks(x + 0.4 - width / 2, datasets, fontsize=7, rotation=15)
    ax.set_ylabel("% difference to VACO")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    _save(fig, path, extra)


def loop_curves(
    groups: dict[tuple[str, str], Group], path: Path, extra: dict[str, Any]
) -> list[str]:
    """Appendix H: the inner loop's weighted BC loss and the outer loop's Q, per VACO group,
    mean over seeds at each logged step."""
    vaco = [g for g in groups.values() if g.algo == "vaco"]
    if not vaco:
        return ["No VACO runs."]
    plt = _figure()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for g in vaco:
        for ax, key in zip(axes, ("train/weighted_bc_loss", "train/outer_q"), strict=True):
            by_step: dict[int, list[float]] = defaultdict(list)
            for run in g.runs:
                for row in read_metrics(run / "metrics.jsonl"):
                    if row.get(key) is not None:
                        by_step[row["step"]].append(row[key])
            steps = sorted(by_step)
            ax.plot(steps, [np.mean(by_step[s]) for s in steps], label=f"{g.dataset} {g.label}")
    axes[0].set_title("inner loop: weighted BC loss", fontsize=9)
    axes[1].set_title("outer loop: Q of pi_phi'(s + noise)", fontsize=9)
    for ax in axes:
        ax.set_xlabel("update")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    _save(fig, path, extra)
    return [f"![inner and outer loop]({path.name})"]


def weight_studies(groups: dict[tuple[str, str], Group], out: Path) -> list[str]:
    """Appendices F and G for every VACO run on mixed-quality data."""
    from vaco.analysis.weights import plot_study, study_run

    lines = [
        "| run | seed | Pearson(w, Q) | Pearson(w, Q - V) | Pearson(episode mean w, return) | weight share by tier | figure |",
        "|---|---|---|---|---|---|---|",
    ]
    found = False
    for g in sorted(groups.values(), key=lambda g: (g.dataset, g.label)):
        task = task_name(g.dataset) or g.dataset
        if g.algo != "vaco" or not any(t in task for t in MIXED_TIERS):
            continue
        for run in g.runs:
            found = True
            if g.pixels:
                # the studies score state vectors; a pixel run's weights read encoded frames
                lines.append(
                    f"| {g.dataset}/{g.label} | {run.name} | not studied on pixels | | | | |"
                )
                continue
            if not (run / "checkpoint.npz").exists():
                # a committed grid cell keeps no checkpoint: its weights cannot be recomputed
                lines.append(f"| {g.dataset}/{g.label} | {run.name} | no checkpoint here | | | | |")
                continue
            study = study_run(run)
            name = f"weights-{g.dataset}-{g.label}-seed{study['seed']}.png"
            plot_study(study, out / name)
            shares = (
                ", ".join(f"{k} {v:.2f}" for k, v in study["weight_share_by_tier"].items()) or "-"
            )
            lines.append(
                f"| {g.dataset}/{g.label} | {study['seed']} | {study['pearson_weight_q']:.3f} | "
                f"{study['pearson_weight_advantage']:.3f} | {study['pearson_episode_weight_return']:.3f} "
                f"| {shares} | ![]({name}) |"
            )
    return lines if found else ["No VACO runs on mixed-quality data."]


def evaluation_noise(groups: dict[tuple[str, str], Group]) -> list[str]:
    """Where a score's noise comes from: the standard error of one evaluation's mean over its
    episodes, against the spread of a seed's last three evaluation scores (the policy
    changing between checkpoints), both in score points, medians over seeds."""
    lines = [
        "| dataset | method | one evaluation: s.e. of its mean | a seed's last three evaluations: std |",
        "|---|---|---|---|",
    ]
    for key in sorted(groups):
        within, between = [], []
        for run, ref in zip(groups[key].runs, groups[key].references, strict=True):
            rows = [r for r in read_metrics(run / "metrics.jsonl") if "eval/score" in r]
            if ref is None or len(rows) < 2:
                continue
            per_point = 100.0 / (ref[1] - ref[0])
            n = groups[key].budget.get("eval_episodes") or 1
            within += [r["eval/return_std"] * per_point / np.sqrt(n) for r in rows[:-1]]
            between.append(float(np.std([r["eval/score"] for r in rows[-3:]])))
        if within and between:
            lines.append(
                f"| {key[0]} | {key[1]} | {np.median(within):.1f} | {np.median(between):.1f} |"
            )
    return lines


def wall_times(groups: dict[tuple[str, str], Group]) -> list[str]:
    """Appendix B: training time per algorithm (per seed, evaluation excluded)."""
    by_algo: dict[str, list[tuple[float, int]]] = defaultdict(list)
    for g in groups.values():
        by_algo[g.label].extend(zip(g.train_time, g.updates, strict=True))
    lines = [
        "| algorithm | runs | updates per run | training s per run (median) | updates/s per seed (median) |",
        "|---|---|---|---|---|",
    ]
    for lab in _ordered(by_algo, groups):
        times = by_algo[lab]
        seconds = float(np.median([t for t, _ in times]))
        rate = float(np.median([u / max(t, 1e-9) for t, u in times]))
        updates = sorted({u for _, u in times})
        lines.append(
            f"| {lab} | {len(times)} | {', '.join(map(str, updates))} | {seconds:.1f} | {rate:.0f} |"
        )
    return lines


PATH_FIELDS = ("outer_states", "meta_signal", "action_term", "schedule")
"""VACO's fields that pick the paper's path or a departure from it (vaco-design.md); the
report says which each column ran."""


def column_lines(groups: dict[tuple[str, str], Group]) -> list[str]:
    """One line per column: its algorithm, the options it set, VACO's path, and whether its
    runs standardised states."""
    lines = []
    for label in _ordered((g.label for g in groups.values()), groups):
        g = next(g for g in groups.values() if g.label == label)
        parts = [f"`{g.algo}`"]
        if g.origin:
            parts.append(f"borrowed from `{g.origin}/`")
        if g.options:
            parts.append("options " + ", ".join(f"{k}={v}" for k, v in sorted(g.options.items())))
        path = {k: v for k, v in g.path.items() if k not in g.options}
        if path:
            parts.append(", ".join(f"{k}={v}" for k, v in path.items()))
        standardised = set().union(*(g.standardised for g in groups.values() if g.label == label))
        if standardised:
            states = {True: "standardised", False: "raw"}[True in standardised]
            parts.append("states " + (states if len(standardised) == 1 else "raw in some runs"))
        lines.append(f"- {label}: " + "; ".join(parts))
    return lines


def write_report(
    root: str | Path,
    out: str | Path | None = None,
    studies: bool = True,
    columns: list[str] | None = None,
    add: list[str] | None = None,
) -> Path:
    """Write report.md, scores.csv and the figures for the runs under ``root`` into ``out``
    (default ROOT/report); returns the markdown's path. ``columns`` keeps those labels, in
    that order; ``add`` borrows labels from other run directories (``DIR:LABEL[,LABEL]``)."""
    root = Path(root)
    out = Path(out) if out else root / "report"
    groups = chosen_columns(collect(root), borrowed_groups(add or []), columns or [], root)
    out.mkdir(parents=True, exist_ok=True)
    seeds = sorted({len(g.finals) for g in groups.values()})
    budgets = sorted({json.dumps(g.budget, sort_keys=True) for g in groups.values()})
    stamps = sorted({s for g in groups.values() for s in g.stamps})
    here = stamp()
    steps = sorted(
        {s for g in groups.values() for s in (g.budget["steps_per_phase"] or {}).values()}
    )
    extra = {
        "seeds": "/".join(map(str, seeds)),
        "updates/phase": "/".join(map(str, steps)),
        "runs": root.name,
    }
    sources = {g.source for g in groups.values()}
    table, rows = score_tables(groups)
    lines = [
        f"# Report: {root.name}",
        "",
        f"Generated by `vaco report` at commit `{here['commit']}` on `{here['machine']}` from the "
        f"run outputs under `{root.name}/`; no number below is typed by hand.",
        "",
        "- Runs made at: " + "; ".join(f"commit `{c}` on `{m}`" for c, m in stamps),
        *simulator_lines(groups),
        *borrowed_lines(groups),
        f"- Seeds per cell: {', '.join(map(str, seeds))}",
        "- Budget: " + "; ".join(budgets),
        "",
        "Columns (VACO's paper path is outer_states=data, meta_signal=paper, action_term=0, "
        "schedule=two-phase):",
        "",
        *column_lines(groups),
        "",
        "## Normalised scores (Tables 1, 2, 4, 5)",
        "",
        "As the paper's tables: datasets in rows, methods in columns, the mean ± std over "
        "seeds (ddof 0) of each seed's final evaluation, with the number of seeds; a success "
        "column (in %) per method where the domain has one. Below it, the same for each "
        "seed's mean of its last three evaluations, and ours against the VACO paper's "
        "published number for the same task and method (its table in brackets, from "
        "`vaco/paper_scores.yaml`, never mixed into ours; `Δ`: our final minus it). Averages "
        "are shown only where every dataset of the row has runs; the best evaluations during "
        "training are in scores.csv.",
    ]
    if any(s != "d4rl" for s in sources) and any(r["paper"] is not None for r in rows):
        lines += [
            "",
            "*Caption: these data are not D4RL's. Datasets of source `vaco` are vaco's own "
            "recordings (Gymnasium v5 environments, the zoo's SAC policies), and the paper's "
            "numbers are on D4RL's v2 files at 1M updates; so the `Δ` columns compare different "
            "data and budgets.*",
        ]
    lines += ["", *table, ""]
    lines += ["## Which comparisons the seeds decide", ""]
    lines += decided_pairs(groups)
    lines += ["", "## Where the noise is: one evaluation against the policy's changes", ""]
    lines += [
        "Standard error of one periodic evaluation's mean over its episodes, and the standard "
        "deviation of a seed's last three evaluation scores (10k updates apart in the grids), "
        "in score points (medians over seeds). When the second is much larger, the policy "
        "itself changes between checkpoints: more evaluation episodes do not steady the score; "
        "more seeds, or more updates, do.",
        "",
    ]
    lines += evaluation_noise(groups)
    lines += [""]
    lines += ["## Figure 3: heuristic weightings against VACO", ""]
    lines += percent_difference_figure(
        groups, HEURISTICS, "Figure 3: heuristic weightings vs VACO", out / "figure3.png", extra
    )
    lines += ["", "## Figure 4: ablations against VACO", ""]
    lines += percent_difference_figure(
        groups, ABLATIONS, "Figure 4: ablations vs VACO", out / "figure4.png", extra
    )
    lines += ["", "## Appendices F and G: what the meta weights track", ""]
    lines += weight_studies(groups, out) if studies else ["Skipped (--no-studies)."]
    lines += ["", "## Appendix H: inner and outer loop", ""]
    lines += loop_curves(groups, out / "loops.png", extra)
    lines += ["", "## Appendix B: training time", ""]
    lines += [
        "Seconds of training per seed (evaluation and compilation excluded) and updates per second, on the machines above.",
        "",
    ]
    lines += wall_times(groups)
    buffer = io.StringIO()
    if rows:
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    write_text(out / "scores.csv", buffer.getvalue())
    return write_text(out / "report.md", "\n".join(lines) + "\n")

"""A sweep that outlives the machine it runs on: each finished cell is committed as it lands.

    python -m benchmarks.grid configs/table1-rebuilt.yaml [--labels bc,iql] [--cells 'Hopper-*/*/seed[34]']
        [--workers 1] [--commit] [--hours 2.5]

The grid's output directory (the config's ``out``, under benchmarks/results/) is tracked by
git. Before training, every dataset the selected cells train on that is missing and is one
of the zoo's tiers (``datasets/Hopper-v5-medium-expert.hdf5``) is recorded at the zoo's
default size, as ``vaco data record hopper-medium-expert-v5`` records it (the same seed
gives the same bytes on any x86-64 CPU with AVX2, `vaco.blas`); a missing
``NAME-bestNN.hdf5`` is NAME.hdf5's best NN% of episodes by return, as ``vaco data filter
NAME.hdf5 NAME-bestNN.hdf5 --best 0.NN`` writes it (NAME recorded first if it is a zoo
tier that is missing). A dataset that differs
from the one the committed cells trained on (their dataset.json) stops the grid before it
runs a cell. Then `vaco.sweep.run_sweep` runs the cells that have no result.json, so a grid
started on a fresh clone skips the committed cells and continues where the last machine
stopped. With ``--commit``, each cell's small files (``COMMITTED``: the result, config,
dataset summary, metrics and cell description, never its checkpoint or policies) are
committed as soon as the cell finishes, one commit per cell, and only those paths, so other
work in the tree is left alone. ``--hours H`` (the machine's time left) starts only the cells
expected to finish within H hours, by the median time of this grid's finished cells of the
same label and dataset, so no cell is cut off half-trained when the machine goes.
``vaco report OUT`` renders whatever has finished.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from vaco.errors import VacoError
from vaco.sweep import Cell, SweepConfig, run_sweep

COMMITTED = ("result.json", "config.yaml", "dataset.json", "metrics.jsonl", "cell.yaml")
"""A finished cell's files that are committed; everything else in its directory is not."""
_ZOO_FILE = re.compile(r"(?P<env>[A-Za-z0-9]+)-v(?P<v>\d+)-(?P<tier>[a-z-]+)\.hdf5")
_BEST_FILE = re.compile(r"(?P<source>.+)-best(?P<percent>\d{1,3})\.hdf5")


def zoo_name(path: Path) -> str | None:
    """The zoo tier a file name stands for (``Hopper-v5-medium-expert.hdf5`` ->
    ``hopper-medium-expert-v5``, as `vaco data record` names its output), else None."""
    match = _ZOO_FILE.fullmatch(path.name)
    return None if match is None else f"{match['env'].lower()}-{match['tier']}-v{match['v']}"


def used_datasets(sweep: SweepConfig, select: Callable[[Cell], bool] | None) -> list[str]:
    """The datasets of ``sweep`` that some selected cell trains on, in the config's order."""
    used = {c.dataset for c in sweep.cells() if select is None or select(c)}
    return [entry.spec for entry in sweep.datasets if entry.spec in used]


def record_missing(sweep: SweepConfig, select: Callable[[Cell], bool] | None = None) -> None:
    """Record each missing dataset of the selected cells that names a zoo tier
    (ENV-vN-TIER.hdf5), and filter each missing ENV-vN-TIER-bestNN.hdf5 from its tier."""
    for spec in used_datasets(sweep, select):
        path = Path(spec)
        best = _BEST_FILE.fullmatch(path.name)
        if best is None:
            record_tier(path)
        elif not path.exists():
            source = path.with_name(f"{best['source']}.hdf5")
            record_tier(source)
            write_best(source, path, int(best["percent"]) / 100)


def record_tier(path: Path) -> None:
    """Record ``path`` from the zoo if it is missing and names a zoo tier."""
    from vaco.cli import print_recorded
    from vaco.data import write_hdf5
    from vaco.recording import zoo

    name = zoo_name(path)
    if path.exists() or name is None:
        return
    parsed = zoo.parse_name(name)
    if parsed is None:
        return
    t0 = time.perf_counter()
    dataset = zoo.rebuild(*parsed)
    write_hdf5(dataset, path)
    print(f"recorded {name} in {time.perf_counter() - t0:.0f} s", flush=True)
    print_recorded(path, dataset)


def write_best(source: Path, path: Path, fraction: float) -> None:
    """Write ``source``'s best ``fraction`` of episodes by return to ``path``."""
    from vaco.cli import print_recorded
    from vaco.data import load_dataset, write_hdf5
    from vaco.data.dataset import best_episodes

    if not source.exists():
        raise VacoError(f"{path} is filtered from {source}, which is missing; record it first")
    kept = best_episodes(load_dataset(str(source)), fraction)
    print_recorded(write_hdf5(kept, path), kept)


SAME_DATA = ("transitions", "episodes", "return_mean")
"""The summary facts by which a dataset must match the one the committed cells trained on."""


def check_same_data(sweep: SweepConfig, select: Callable[[Cell], bool] | None = None) -> None:
    """Stop, with a one-line error, when a dataset differs from the one this grid's committed
    cells were trained on (their dataset.json): cells on two recordings are not one table. A
    recording made on another machine can differ (the BLAS kernels, `vaco.blas`)."""
    from vaco.data import load_dataset
    from vaco.sweep import dataset_name

    out = Path(sweep.out or "")
    for spec in used_datasets(sweep, select):
        committed = sorted(out.glob(f"{dataset_name(spec)}/*/seed*/dataset.json"))
        if not committed or not Path(spec).exists():
            continue
        then = json.loads(committed[0].read_text(encoding="utf-8"))["dataset"]
        now = load_dataset(spec).summary()
        if any(not math.isclose(now[k], then[k], rel_tol=1e-9) for k in SAME_DATA):
            shown = ", ".join(f"{k} {now[k]:g} against {then[k]:g}" for k in SAME_DATA)
            raise VacoError(
                f"{spec} is not the recording the committed cells under {out} trained on "
                f"({shown}; {committed[0]}); record it where they were recorded (with the "
                f"same BLAS kernels, vaco.blas), or move those cells away to start anew"
            )


def commit_cell(cell: Cell, directory: Path, tries: int = 5) -> None:
    """One commit holding this cell's `COMMITTED` files, and only them, in the git
    repository that holds the cell (links resolved, so the code may run from elsewhere)."""
    directory = directory.resolve()
    files = [str(directory / name) for name in COMMITTED if (directory / name).exists()]
    sweep_file = directory.parents[2] / "sweep.yaml"
    if sweep_file.exists():
        files.append(str(sweep_file))
    message = f"Grid cell {cell.key} ({directory.parents[2].name})"

    def git(*args: str) -> bool:
        return subprocess.run(["git", *args], cwd=directory, capture_output=True).returncode == 0

    for attempt in range(tries):
        done = git("add", "-f", "--", *files) and git("commit", "-q", "-m", message, "--", *files)
        if done:
            print(f"committed {cell.key}", flush=True)
            return
        time.sleep(2.0 * (attempt + 1))  # another git command holds the index lock
    print(f"warning: could not commit {cell.key}; commit {directory} by hand", file=sys.stderr)


def selection(sweep: SweepConfig, labels: str, patterns: str) -> Callable[[Cell], bool] | None:
    """The cells ``--labels a,b`` and ``--cells GLOB,GLOB`` (over keys DATASET/LABEL/seedN)
    keep, or None for the whole grid; a label or a pattern that keeps no cell is an error."""
    wanted = set(labels.split(",")) if labels else None
    unknown = (wanted or set()) - {a.label for a in sweep.algos}
    if unknown:
        raise VacoError(f"--labels: {sorted(unknown)} are not in the grid {sweep.name}")
    globs = [g for g in patterns.split(",") if g]
    keys = [c.key for c in sweep.cells()]
    for glob in globs:
        if not fnmatch.filter(keys, glob):
            raise VacoError(
                f"--cells: {glob!r} matches no cell of {sweep.name}; keys read like {keys[0]}"
            )
    if wanted is None and not globs:
        return None

    def keep(cell: Cell) -> bool:
        by_label = wanted is None or cell.label in wanted
        return by_label and (not globs or any(fnmatch.fnmatch(cell.key, g) for g in globs))

    return keep


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("config", help="a sweep config (configs/*.yaml) with an `out` folder")
    parser.add_argument("--labels", default="", help="only these algorithm labels (a,b,c)")
    parser.add_argument(
        "--cells", default="", help="only the cells whose key (DATASET/LABEL/seedN) fits a,b"
    )
    parser.add_argument("--workers", type=int, default=None, help="cells side by side")
    parser.add_argument("--commit", action="store_true", help="commit each cell as it lands")
    parser.add_argument(
        "--hours",
        type=float,
        default=None,
        help="the machine's time left: start only the cells expected to finish in it",
    )
    args = parser.parse_args(argv)
    try:
        sweep = SweepConfig.load(args.config)
        select = selection(sweep, args.labels, args.cells)
        if not sweep.out:
            raise VacoError(f"{args.config}: give the grid an `out` folder to commit into")
        record_missing(sweep, select)
        check_same_data(sweep, select)
        report = run_sweep(
            sweep,
            workers=args.workers,
            progress_bar=False,
            on_done=commit_cell if args.commit else None,
            select=select,
            hours=args.hours,
        )
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(report['done'])} cells finished, {len(report['failed'])} failed")
    if report["left"]:
        print(f"{len(report['left'])} cells left for a later start: {', '.join(report['left'])}")
    return 1 if report["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())

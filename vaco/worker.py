"""Entry point of one worker process: ``python -m vaco.worker [--cell] DIR CORE``.

It pins itself to its core (unless CORE is -1) and asks to die with its parent before JAX is
imported, so XLA sizes its thread pool for one core and a killed run leaves no stray
writers. As a worker of `vaco.loop.parallel` it runs the training loop over its seeds in DIR,
resuming from DIR's checkpoint if there is one, and marks DIR done. With ``--cell`` it trains
(or resumes) one sweep cell (`vaco.sweep.run_cell`).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from pathlib import Path


def _pin(core: int) -> None:
    if core >= 0 and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {core})
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def main(argv: list[str]) -> int:
    cell = argv[:1] == ["--cell"]
    argv = argv[1:] if cell else argv
    wdir, core = Path(argv[0]), int(argv[1])
    _pin(core)
    if cell:
        return _cell(wdir)
    import yaml

    from vaco.data import Preprocessing
    from vaco.errors import VacoError
    from vaco.io import write_text
    from vaco.loop.run import Run, RunConfig, RunDir
    from vaco.loop.train import train_loop

    out = RunDir(wdir)
    if out.done.exists():
        return 0
    try:
        spec = yaml.safe_load(out.worker_spec.read_text(encoding="utf-8"))
        run = Run(
            RunConfig.from_dict(spec["run"]),
            Preprocessing.from_dict(spec["preprocessing"]),
            spec.get("domain_options"),
        )
        run.tuning = spec.get("tuning") or {}
        train_loop(run, out, resume=out.checkpoint.exists(), progress_bar=False)
        write_text(out.done, "done\n")
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    return 0


def _cell(directory: Path) -> int:
    from vaco.errors import VacoError
    from vaco.sweep import run_cell

    try:
        run_cell(directory)
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Entry point of one worker process of `vaco.parallel`: ``python -m vaco._worker DIR CORE``.

It pins itself to its core and asks to die with its parent before JAX is imported, so XLA
sizes its thread pool for one core and a killed run leaves no stray writers.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from pathlib import Path


def _pin(core: int) -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {core})
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def main(argv: list[str]) -> int:
    wdir, core = Path(argv[0]), int(argv[1])
    _pin(core)
    import yaml

    from vaco.errors import VacoError
    from vaco.train import RunConfig, train

    if (wdir / "result.json").exists():
        return 0
    try:
        spec = yaml.safe_load((wdir / "worker.yaml").read_text(encoding="utf-8"))
        train(
            RunConfig.from_dict(spec),
            wdir,
            resume=(wdir / "config.yaml").exists(),
            progress_bar=False,
        )
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

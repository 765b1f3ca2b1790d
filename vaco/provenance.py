"""Where a result came from: the source commit and the machine, stamped on every result file
and figure vaco writes."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path
from typing import Any


def commit_id() -> str:
    """The source tree's git commit, with ``-dirty`` for uncommitted changes; else unknown."""
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()

    try:
        sha = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return sha + ("-dirty" if dirty else "")


def machine_id() -> str:
    """``ARCH-NcpuCORES-BACKEND``, e.g. ``x86_64-2cpu-cpu``."""
    import jax

    return f"{platform.machine()}-{os.cpu_count()}cpu-{jax.default_backend()}"


def stamp() -> dict[str, str]:
    return {"commit": commit_id(), "machine": machine_id()}


def stamp_figure(fig: Any, **extra: Any) -> None:
    """A one-line footer on a matplotlib figure: commit, machine and ``extra`` (seeds, budget)."""
    s = stamp()
    parts = [f"commit {s['commit'][:12]}", s["machine"], *(f"{k} {v}" for k, v in extra.items())]
    fig.text(0.995, 0.005, " · ".join(parts), ha="right", va="bottom", fontsize=6, alpha=0.7)

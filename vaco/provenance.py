"""Where a result came from: the source commit and the machine, stamped on every result file
and figure vaco writes."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from vaco.blas import kernels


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


def usable_cores() -> list[int]:
    """The CPU cores this process may run on (its affinity, where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 1))


def machine_id() -> str:
    """``ARCH-NcpuCORES-BACKEND``, e.g. ``x86_64-2cpu-cpu``."""
    import jax

    return f"{platform.machine()}-{os.cpu_count()}cpu-{jax.default_backend()}"


SIMULATORS = ("mujoco", "gymnasium", "gymnasium-robotics", "dm-control")
"""The packages whose versions decide what an environment computes."""


def simulator_versions() -> dict[str, str]:
    """The installed version of each of `SIMULATORS` (read from the package metadata, so
    nothing is imported); a package that is not installed is left out."""
    found = {}
    for name in SIMULATORS:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


def recorded_with() -> dict[str, str]:
    """What a recording stores of the code that made it: `simulator_versions` and the BLAS
    kernels its policies ran on (`vaco.blas`; they decide the bytes as much as MuJoCo does)."""
    return {**simulator_versions(), "blas": kernels()}


def stamp() -> dict[str, str]:
    return {"commit": commit_id(), "machine": machine_id()}


def stamp_figure(fig: Any, **extra: Any) -> None:
    """A one-line footer on a matplotlib figure: commit, machine and ``extra`` (seeds, budget)."""
    s = stamp()
    parts = [f"commit {s['commit'][:12]}", s["machine"], *(f"{k} {v}" for k, v in extra.items())]
    fig.text(0.995, 0.005, " · ".join(parts), ha="right", va="bottom", fontsize=6, alpha=0.7)

"""One BLAS kernel family on every x86-64 CPU, so that a recording is the same bytes anywhere.

NumPy's wheels ship OpenBLAS built for many CPUs at once, and it picks its kernels when it
loads: SkylakeX's (AVX-512) on a CPU that has AVX-512, Haswell's (AVX2) on most others. The
two round a policy's matrix products differently in the last bit, and a rollout is chaotic:
the zoo's Walker2d-v5 medium-replay, recorded with seed 0, had 745 episodes on an AVX-512
host and 732 on the AVX2 hosts that recorded the committed grid cells. A grid continued on
another machine must train on the same data, so `pin_kernels` asks OpenBLAS for Haswell's
kernels on every x86-64 CPU that has AVX2 (with that setting the AVX-512 host recorded the
732 episodes). It has to run before NumPy is first imported, so `vaco/__init__.py` calls it;
a script that imports NumPy before vaco keeps the CPU's own kernels, and `kernels()` (stored
in every recording's metadata) says which ran. JAX does not use OpenBLAS: training is not
affected.
"""

from __future__ import annotations

import os
import platform

PINNED = "Haswell"
"""The OpenBLAS core type asked for: AVX2 kernels, the most common x86-64 family."""
CORETYPE = "OPENBLAS_CORETYPE"


def has_avx2() -> bool:
    """Whether this CPU reports AVX2 (Linux's /proc/cpuinfo; elsewhere False, so nothing is
    pinned: a kernel the CPU lacks would stop the process)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return "avx2" in line.split()
    except OSError:
        return False
    return False


def pin_kernels() -> None:
    """Ask OpenBLAS for `PINNED`'s kernels on an x86-64 CPU with AVX2, unless the caller set
    ``OPENBLAS_CORETYPE`` already."""
    if CORETYPE in os.environ or platform.machine().lower() not in ("x86_64", "amd64"):
        return
    if has_avx2():
        os.environ[CORETYPE] = PINNED


def kernels() -> str:
    """The BLAS NumPy runs and its kernel family, e.g. ``openblas 0.3.31 Haswell``."""
    from threadpoolctl import threadpool_info

    for pool in threadpool_info():
        if pool.get("user_api") == "blas":
            parts = [pool.get("internal_api"), pool.get("version"), pool.get("architecture")]
            return " ".join(str(p) for p in parts if p)
    return "unknown"

"""Atomic file writes: every file vaco writes appears whole or not at all.

`atomic_write` writes to a temporary name in the target's folder and renames it over the
target, so a killed writer leaves the old file or the new one, never half of one; a failed
write leaves nothing behind and raises a one-line `VacoError`.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vaco.errors import VacoError


def io_error(path: Path, exc: OSError) -> VacoError:
    reason = exc.strerror or str(exc)
    return VacoError(f"{path}: could not write ({reason}); free some disk space or fix permissions")


def atomic_write(path: str | os.PathLike[str], write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` to fill a temporary file, then rename it to ``path``."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise io_error(path, exc) from exc
    tmp = Path(name)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except OSError as exc:
        raise io_error(path, exc) from exc
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_config(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A YAML config file's top-level mapping (``yaml.safe_load``), or a one-line error."""
    import yaml

    p = Path(path)
    if not p.exists():
        raise VacoError(f"{path}: no such config file")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise VacoError(
            f"{path}: not valid YAML ({exc.__class__.__name__}); fix the syntax"
        ) from exc
    if not isinstance(data, dict):
        raise VacoError(f"{path}: expected a mapping of settings at the top level")
    return data


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_json(path: str | os.PathLike[str], data: Any) -> Path:
    return write_text(path, json.dumps(data, indent=2, default=float) + "\n")


def read_assignments(items: list[str]) -> dict[str, Any]:
    """``FIELD=VALUE`` pairs (a benchmark script's ``--set``), each value read as YAML reads
    it (``false``, ``0.3``, ``cosine``), so they arrive typed as a config file's would."""
    import yaml

    out = {}
    for text in items:
        if "=" not in text:
            raise VacoError(f"expected FIELD=VALUE, got {text!r}")
        key, value = text.split("=", 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


def mean_std(mean: float, std: float | None, digits: int = 1) -> str:
    """A mean and its spread as every table and printout of vaco writes them: ``12.3 ± 4.5``
    (the mean alone where there is no spread)."""
    return f"{mean:.{digits}f}" if std is None else f"{mean:.{digits}f} ± {std:.{digits}f}"

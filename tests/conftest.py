"""Shared fixtures: files in the exact real layouts, written by the tests themselves.

Before anything imports NumPy or JAX, this module makes the suite fit the machine:

- each pytest-xdist worker is pinned to its own core, so a worker's XLA and BLAS threads, and
  the training processes it starts (which inherit the pin, and whose ``parallel: auto``
  then resolves to vmap on one core), never compete with the other worker's;
- XLA's persistent compilation cache is shared by every worker and subprocess of one run
  (a fresh folder, removed at the end), so a program that several tests build, with the
  same shapes, compiles once. The cached program is the compiled program: numbers do not
  change;
- XLA's CPU backend compiles at LLVM's optimisation level 0 and without its new fusion
  emitters (`FAST_COMPILE`): most tests compile programs to run a few updates, and so they
  compile faster, to the stored reference numbers (`test_reference`). Measured on tiny VACO,
  IQL and CQL updates, one core: level 0 took 25-40% less time than the default, and the
  older fusion path then 2.4 times less again (5.1 s against 12.2 s for the four programs),
  where the programs run 1.4 times slower. Run-bound training, where both are the slower,
  runs in a child process with `default_compile_env()` (the projectile runs of
  `test_learning`);
- OpenBLAS gets the kernels `vaco` asks for before NumPy loads (`vaco.blas`), so a run in
  this process and one in a `vaco` subprocess compute NumPy's side (evaluation, the
  calibration metrics) alike: with the CPU's own AVX-512 kernels here and Haswell's in the
  subprocess, the resume test's metrics differed in their last bits.
"""

from __future__ import annotations

import os
import shutil
import tempfile

ALL_CORES: set[int] = set()
"""The cores this process could use before it was pinned (empty when it was not)."""


def _pin_xdist_worker() -> None:
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    count = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "0") or 0)
    if not worker.startswith("gw") or not hasattr(os, "sched_setaffinity"):
        return
    available = sorted(os.sched_getaffinity(0))
    ALL_CORES.update(available)
    if 1 < count <= len(available):
        os.sched_setaffinity(0, {available[int(worker[2:]) % len(available)]})


_pin_xdist_worker()
_OWN_CACHE: str | None = None
"""The compilation cache this process made (the controller's; workers inherit its path)."""
if "JAX_COMPILATION_CACHE_DIR" not in os.environ:
    _OWN_CACHE = tempfile.mkdtemp(prefix="vaco-tests-xla-")
    os.environ["JAX_COMPILATION_CACHE_DIR"] = _OWN_CACHE
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "0")
FAST_COMPILE = ("--xla_backend_optimization_level=0", "--xla_cpu_use_fusion_emitters=false")
for _flag in FAST_COMPILE:
    if _flag.split("=")[0] not in os.environ.get("XLA_FLAGS", ""):
        os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {_flag}".strip()


from vaco.blas import pin_kernels  # noqa: E402

pin_kernels()  # as `vaco` does before NumPy loads, so in-process runs match the CLI's


def default_compile_env() -> dict[str, str]:
    """This process's environment with XLA's default compilation (level and fusion), for a child
    process whose work is run-bound rather than compile-bound."""
    flags = " ".join(f for f in os.environ["XLA_FLAGS"].split() if f not in FAST_COMPILE)
    return {**os.environ, "XLA_FLAGS": flags}


from pathlib import Path  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


def pytest_sessionfinish(session: pytest.Session) -> None:
    """The process that made the compilation cache removes it."""
    if _OWN_CACHE is not None:
        shutil.rmtree(_OWN_CACHE, ignore_errors=True)


TINY = {"hidden": 32, "batch_size": 64}


def write_d4rl_file(
    path: Path,
    episode_lengths: list[int],
    timeout_eps: set[int],
    *,
    obs_dim: int = 3,
    act_dim: int = 2,
    next_obs: bool = False,
    dtype: type = np.float32,
    extras: bool = True,
) -> dict[str, np.ndarray]:
    """A D4RL-layout file: episodes back to back; episodes in ``timeout_eps`` end by timeout,
    the others by termination (the last episode may be cut by the file's end if listed in
    neither). Observations encode (episode, step) so tests can check every transition."""
    obs, acts, rews, terms, touts, nxt = [], [], [], [], [], []
    for e, length in enumerate(episode_lengths):
        for t in range(length + 1):
            o = np.full(obs_dim, 100 * e + t, dtype=np.float64)
            if t < length:
                obs.append(o)
                acts.append(np.full(act_dim, 0.01 * t))
                rews.append(float(e + 1))
                last = t == length - 1
                terms.append(last and e not in timeout_eps)
                touts.append(last and e in timeout_eps)
            if t > 0:
                nxt.append(o)
    data = {
        "observations": np.asarray(obs, dtype),
        "actions": np.asarray(acts, dtype),
        "rewards": np.asarray(rews, dtype),
        "terminals": np.asarray(terms, bool),
        "timeouts": np.asarray(touts, bool),
    }
    if next_obs:
        data["next_observations"] = np.asarray(nxt, dtype)
    with h5py.File(path, "w") as f:
        for key, value in data.items():
            f.create_dataset(key, data=value)
        if extras:
            f.create_dataset("infos/qpos", data=np.zeros((len(obs), 2)))
            f.create_group("metadata").attrs["algorithm"] = "SAC"
    return data


@pytest.fixture
def d4rl_file(tmp_path: Path) -> Path:
    path = tmp_path / "hopper_medium-v2.hdf5"
    write_d4rl_file(path, [4, 3, 5], timeout_eps={1})
    return path


def blob_episode(
    rng: np.random.Generator, rows: int, size: int, act_dim: int = 2
) -> dict[str, np.ndarray]:
    """One episode in V-D4RL's row convention (row t: frame t and the action and reward that
    led to it; row 0's action is zero), its frames (rows, size, size, 3) uint8 showing a blob
    at the state, which the actions push towards the centre: actions are a function of what
    the frames show."""
    pos = rng.uniform(0.2, 0.8, 2)
    ys, xs = np.mgrid[0:size, 0:size] / size
    images, actions, rewards = [], [np.zeros(act_dim)], [0.0]
    for t in range(rows):
        blob = np.exp(-((xs - pos[0]) ** 2 + (ys - pos[1]) ** 2) / 0.01)
        images.append(np.stack([blob * 255, blob * 128, (1 - blob) * 64], -1).astype(np.uint8))
        if t < rows - 1:
            a = np.clip(np.resize(2.0 * (0.5 - pos), act_dim) + rng.normal(0, 0.05, act_dim), -1, 1)
            pos = np.clip(pos + 0.05 * a[:2] + rng.normal(0, 0.01, 2), 0.05, 0.95)
            actions.append(a)
            rewards.append(1.0 - float(np.abs(pos - 0.5).sum()))
    return {
        "image": np.stack(images),
        "action": np.asarray(actions, np.float32),
        "reward": np.asarray(rewards, np.float32),
        "discount": np.ones(rows, np.float32),
    }


def write_vd4rl_npz(folder: Path, episodes: list[dict[str, np.ndarray]]) -> list[Path]:
    """V-D4RL's 64px layout, as its DreamerV2 replay saves episodes: one savez_compressed
    file per episode named TIMESTAMP-UUID-LENGTH.npz (LENGTH = rows - 1), keys image, action,
    reward, discount, is_first, is_last, is_terminal."""
    import uuid

    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, ep in enumerate(episodes):
        rows = len(ep["action"])
        flags = {
            "is_first": np.arange(rows) == 0,
            "is_last": np.arange(rows) == rows - 1,
            "is_terminal": np.zeros(rows, bool),
        }
        path = folder / f"20220601T1200{i:02d}-{uuid.uuid4().hex}-{rows - 1}.npz"
        np.savez_compressed(path, **ep, **flags)
        paths.append(path)
    return paths


def write_vd4rl_hdf5(path: Path, episodes: list[dict[str, np.ndarray]]) -> Path:
    """One of V-D4RL's 84px shards, as its npz_to_hdf5 script writes them: episodes back to
    back, observation channels first, step_type 0/1/2, every array gzip-compressed."""
    out = {
        "action": np.concatenate([e["action"] for e in episodes]),
        "discount": np.concatenate([e["discount"] for e in episodes]),
        "observation": np.concatenate([e["image"].transpose(0, 3, 1, 2) for e in episodes]),
        "reward": np.concatenate([e["reward"] for e in episodes]),
        "step_type": np.concatenate([np.r_[0, np.ones(len(e["action"]) - 2), 2] for e in episodes]),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        for key, value in out.items():
            f.create_dataset(key, data=value, compression="gzip")
    return path

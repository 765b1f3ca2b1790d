"""Pixel datasets and updates: what V-D4RL-sized data costs when every frame is stored once,
and how fast vaco's algorithms update on 84px frame stacks.

Writes ``--transitions`` transitions of 84px frames as V-D4RL's 84px hdf5 shards (episodes of
501 rows, gzip-compressed, channels first), reads them back with `vaco.data.vd4rl.read_vd4rl`,
and prints the frames' bytes, the process's resident memory before and after the read and its
peak (a reader that built stacked observations would need 3x the frames for them and 3x more
for the next observations). It then moves the dataset to the device (`pixel_device_arrays`),
drops the host copy, and times the compiled sampler that builds batch-256 frame stacks by
index (median of ``--reps``). The frames show a moving blob (`benchmarks.pixels.blob_frames`);
their content does not change the memory, only how well the shards compress.

Then (``--speed``) it times compiled updates of BC, DrQ+BC (TD3+BC behind the encoder), IQL
and VACO's bi-level phase on batch-256 stacks of 84px frames (`pixel_update_rates`), and the
share of an update spent in the encoder: an update that only augments, encodes and
back-propagates through the encoder, timed in the same passes, over DrQ+BC's.

    python -m benchmarks.pixels                     # 100k transitions: ~2.1 GB of frames
    python -m benchmarks.pixels --transitions 5000  # a quick look
    python -m benchmarks.pixels --speed-only        # updates/s only
"""

from __future__ import annotations

import argparse
import functools
import gc
import resource
import tempfile
import time
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks.common import write_result
from benchmarks.throughput import numpy_matmul_ceiling
from vaco.algos import ALGORITHMS, make_config
from vaco.algos.pixels import PixelAlgorithm, random_shift
from vaco.data.dataset import DatasetInfo
from vaco.data.pixels import EpisodeRows, from_episodes
from vaco.data.sampling import PixelArrays, pixel_device_arrays, sample_pixel_batch
from vaco.data.vd4rl import read_vd4rl, write_vd4rl_hdf5
from vaco.loop.run import Carry, make_chunk
from vaco.provenance import machine_id

SPEED_ALGOS = ("bc", "td3bc", "iql", "vaco")

ROWS = 501  # V-D4RL's episode: 500 actions after the first frame
EPISODES_PER_SHARD = 20


def rss_mb() -> float:
    """The resident set size now, in MB (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def blob_frames(rng: np.random.Generator, rows: int, size: int) -> np.ndarray:
    """(rows, 3, size, size) uint8: a blob drifting across a gradient."""
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float32) / size
    pos = rng.uniform(0.2, 0.8, 2)
    out = np.empty((rows, 3, size, size), np.uint8)
    for t in range(rows):
        pos = np.clip(pos + rng.normal(0, 0.02, 2), 0.05, 0.95)
        blob = np.exp(-((xs - pos[0]) ** 2 + (ys - pos[1]) ** 2) / 0.01)
        out[t, 0] = blob * 255
        out[t, 1] = xs * 200
        out[t, 2] = (1 - blob) * 64
    return out


def write_shards(folder: Path, episodes: int, size: int, seed: int = 0) -> None:
    """V-D4RL's 84px layout (`vaco.data.vd4rl.write_vd4rl_hdf5`): shards of whole 501-row
    episodes, gzip-compressed."""
    rng = np.random.default_rng(seed)
    for shard in range(0, episodes, EPISODES_PER_SHARD):
        rows = []
        for k in range(min(EPISODES_PER_SHARD, episodes - shard)):
            actions = rng.uniform(-1, 1, (ROWS, 6)).astype(np.float32)
            actions[0] = 0.0
            rewards = rng.uniform(0, 1, ROWS).astype(np.float32)
            frames = blob_frames(rng, ROWS, size)
            rows.append(EpisodeRows(frames, actions, rewards, np.ones(ROWS, np.float32), str(k)))
        write_vd4rl_hdf5(rows, folder / f"{shard // EPISODES_PER_SHARD}.hdf5")


def synthetic_pixels(episodes: int, rows: int, size: int, seed: int = 0) -> PixelArrays:
    """Device arrays of random frames (content does not change an update's cost)."""
    rng = np.random.default_rng(seed)
    eps = [
        EpisodeRows(
            rng.integers(0, 256, (rows, 3, size, size), dtype=np.uint8),
            rng.uniform(-1, 1, (rows, 6)).astype(np.float32),
            rng.uniform(0, 1, rows).astype(np.float32),
            np.ones(rows, np.float32),
            f"synthetic {k}",
        )
        for k in range(episodes)
    ]
    return pixel_device_arrays(from_episodes(eps, DatasetInfo(name="synthetic")))


def pixel_update_rates(
    size: int, batch: int, updates: int, reps: int, algos: tuple[str, ...] = SPEED_ALGOS
) -> dict[str, Any]:
    """Updates/s of each algorithm's last phase on ``size``-px stacks (median of ``reps``
    interleaved timings of ``updates`` compiled updates), and the encoder's share of
    DrQ+BC's update."""
    data = synthetic_pixels(4, 101, size)
    stack = 3
    sample = functools.partial(sample_pixel_batch, stack=stack)
    compiled: dict[str, Any] = {}
    carries: dict[str, Any] = {}
    for name in (*algos, "encoder only"):
        algo = PixelAlgorithm(
            ALGORITHMS["bc" if name == "encoder only" else name].cls,
            make_config("bc" if name == "encoder only" else name, {"batch_size": batch}),
            (3 * stack, size, size),
            6,
        )
        update = algo.phases(updates)[-1].update
        if name == "encoder only":
            update = _encoder_only(algo)
        key = jax.random.split(jax.random.PRNGKey(0))[None]
        carry = Carry(jax.vmap(algo.init)(key[:, 0]), key[:, 1])
        fn = make_chunk(update, updates, batch, 1, sample, jax.default_backend() == "cpu")
        t0 = time.perf_counter()
        compiled[name] = fn.lower(carry, data).compile()
        carries[name], metrics = compiled[name](carry, data)  # warm-up
        jax.block_until_ready(metrics)
        print(f"  {name}: compiled and warmed up in {time.perf_counter() - t0:.0f} s", flush=True)
    times: dict[str, list[float]] = {name: [] for name in compiled}
    for _ in range(reps):
        for name, fn in compiled.items():
            t0 = time.perf_counter()
            carries[name], metrics = fn(carries[name], data)
            jax.block_until_ready(metrics)
            times[name].append(time.perf_counter() - t0)
    rates = {name: updates / float(np.median(t)) for name, t in times.items()}
    share = None
    if "td3bc" in rates:
        share = rates["td3bc"] / rates["encoder only"]  # t_encoder / t_update
    return {
        "image_size": size,
        "batch": batch,
        "updates_per_s": rates,
        "encoder_share_drqbc": share,
    }


def _encoder_only(algo: PixelAlgorithm) -> Any:
    """An update with only the encoder's work: augment both stacks, encode them, and step the
    encoder on a loss of its features (what every pixel update does besides its own nets)."""
    from vaco.algos.base import apply_grads

    def update(state: Any, batch: Any, key: Any) -> tuple[Any, dict[str, Any]]:
        k1, k2 = jax.random.split(key)
        obs = random_shift(batch.observations, k1, algo.config.pixel_shift)
        nxt = random_shift(batch.next_observations, k2, algo.config.pixel_shift)

        def loss(params: Any) -> Any:
            f = algo.encoder.apply(params, obs)
            g = jax.lax.stop_gradient(algo.encoder.apply(params, nxt))
            return jnp.mean((f - g) ** 2)

        value, grads = jax.value_and_grad(loss)(state.encoder.params)
        encoder = apply_grads(algo.encoder_opt, state.encoder, grads)
        return state._replace(encoder=encoder), {"encoder_loss": value}

    return update


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--transitions", type=int, default=100_000)
    parser.add_argument("--size", type=int, default=84)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--reps", type=int, default=50)
    parser.add_argument("--updates", type=int, default=5, help="updates per timed call")
    parser.add_argument("--speed-reps", type=int, default=3)
    parser.add_argument("--speed-only", action="store_true")
    parser.add_argument("--speed-algos", default=",".join(SPEED_ALGOS))
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    episodes = -(-args.transitions // (ROWS - 1))
    gflops = numpy_matmul_ceiling(3)
    print(f"{machine_id()}: NumPy 2048^3 matmul {gflops:.0f} GFLOP/s")
    algos = tuple(a for a in args.speed_algos.split(",") if a)
    speed: dict[str, Any] = {}
    if algos:  # --speed-algos "" measures memory only
        speed = pixel_update_rates(args.size, args.batch, args.updates, args.speed_reps, algos)
        for name, rate in speed["updates_per_s"].items():
            print(f"{name:<14} {rate:8.3f} updates/s ({args.size}px, batch {args.batch})")
        if speed["encoder_share_drqbc"] is not None:
            print(f"encoder share of a DrQ+BC update: {speed['encoder_share_drqbc']:.2f}")
    if args.speed_only:
        write_result(f"pixels-speed-{machine_id()}", {"numpy_gflops": gflops, **speed}, args.out)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "84px"
        folder.mkdir()
        t0 = time.perf_counter()
        write_shards(folder, episodes, args.size)
        write_s = time.perf_counter() - t0
        on_disk = sum(p.stat().st_size for p in folder.iterdir()) / 2**20
        gc.collect()
        before = rss_mb()
        t0 = time.perf_counter()
        ds = read_vd4rl(folder)
        read_s = time.perf_counter() - t0
        after = rss_mb()
    frames_mb = ds.frames.nbytes / 2**20
    stacked_mb = 2 * ds.stack * frames_mb  # observations and next observations, stacked
    data = pixel_device_arrays(ds)
    n, stack = ds.n_transitions, ds.stack
    del ds
    gc.collect()
    on_device = rss_mb()
    sample = jax.jit(sample_pixel_batch, static_argnums=(2, 3))
    jax.block_until_ready(sample(data, jax.random.key(0), args.batch, stack))
    times = []
    for rep in range(args.reps):
        t0 = time.perf_counter()
        jax.block_until_ready(sample(data, jax.random.key(rep + 1), args.batch, stack))
        times.append(time.perf_counter() - t0)
    report = {
        "numpy_gflops": gflops,
        "transitions": n,
        "episodes": episodes,
        "image_size": args.size,
        "frame_stack": stack,
        "frames_mb": frames_mb,
        "stacked_copies_would_need_mb": stacked_mb,
        "shards_on_disk_mb": on_disk,
        "write_s": write_s,
        "read_s": read_s,
        "rss_before_read_mb": before,
        "rss_after_read_mb": after,
        "rss_on_device_host_copy_dropped_mb": on_device,
        "peak_rss_mb": peak_rss_mb(),
        "sample_batch": args.batch,
        "sample_ms_median": 1e3 * float(np.median(times)),
        "speed": speed,
    }
    for key, value in report.items():
        if key == "speed":
            continue
        print(f"{key:<36} {value:.1f}" if isinstance(value, float) else f"{key:<36} {value}")
    write_result(f"pixels-memory-{machine_id()}", report, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

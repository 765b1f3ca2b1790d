"""Behaviour policies: SAC training speed (vaco's SAC against sbx-rl's) and the time to
rebuild D4RL-sized tiers from the shipped zoo.

SAC speed is environment steps per second on Hopper-v5 with 256x256 networks and one update
per step, after ``learning_starts`` (compilation and the random warm-up excluded: each
measurement times a short and a long run and divides the difference). vaco and sbx alternate,
``--repeats`` times, and medians are reported. sbx-rl pulls in torch through Stable
Baselines3, so it is not a vaco dependency: give ``--sbx-python`` an interpreter that has it
(``pip install torch==2.13.0 sbx-rl`` in a separate environment), or it is skipped.

    python -m benchmarks.behaviour --sbx-python /path/to/venv/bin/python
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from benchmarks.common import write_result
from vaco.provenance import machine_id

ENV, WARMUP, SHORT, LONG = "Hopper-v5", 1000, 500, 3500

SBX_SCRIPT = f"""
import time, gymnasium as gym
from sbx import SAC
def run(n):
    model = SAC("MlpPolicy", gym.make("{ENV}"), learning_starts={WARMUP}, seed=0, verbose=0)
    start = time.perf_counter(); model.learn(n); return time.perf_counter() - start
short, long = run({WARMUP + SHORT}), run({WARMUP + LONG})
print(({LONG} - {SHORT}) / (long - short))
"""


def vaco_rate(train_every: int) -> float:
    from vaco.recording.sac import SACConfig, train_sac

    cfg = SACConfig(
        learning_starts=WARMUP, train_every=train_every, snapshot_every=10**9, eval_episodes=1
    )
    times = []
    for steps in (WARMUP + SHORT, WARMUP + LONG):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            train_sac(ENV, steps, Path(tmp), 0, cfg)
            times.append(time.perf_counter() - start)
    return (LONG - SHORT) / (times[1] - times[0])


def sbx_rate(python: str) -> float:
    out = subprocess.run([python, "-c", SBX_SCRIPT], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def rebuild_seconds(tier: str, size: int | None) -> tuple[float, int]:
    from vaco.recording import zoo

    start = time.perf_counter()
    ds = zoo.rebuild(ENV, tier, size, 0)
    return time.perf_counter() - start, ds.n_transitions


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sbx-python", default=None, help="an interpreter with sbx-rl installed")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rebuild-size", type=int, default=1_000_000)
    args = parser.parse_args()
    rates: dict[str, list[float]] = {"vaco_train_every_8": [], "vaco_train_every_1": []}
    if args.sbx_python:
        rates["sbx"] = []
    for r in range(args.repeats):
        rates["vaco_train_every_8"].append(vaco_rate(8))
        rates["vaco_train_every_1"].append(vaco_rate(1))
        if args.sbx_python:
            rates["sbx"].append(sbx_rate(args.sbx_python))
        print(f"repeat {r}: " + ", ".join(f"{k} {v[-1]:.0f}" for k, v in rates.items()))
    medians = {k: statistics.median(v) for k, v in rates.items()}
    report: dict[str, object] = {
        "env": ENV,
        "sac_steps_per_s": rates,
        "sac_steps_per_s_median": medians,
    }
    if "sbx" in medians:
        report["vaco_over_sbx"] = medians["vaco_train_every_8"] / medians["sbx"]
    rebuild = {}
    for tier, size in (("medium", args.rebuild_size), ("medium-replay", None)):
        seconds, n = rebuild_seconds(tier, size)
        rebuild[tier] = {"seconds": seconds, "transitions": n}
        print(f"rebuilt {ENV} {tier}: {n} transitions in {seconds:.1f} s")
    report["rebuild"] = rebuild
    print(", ".join(f"{k}: {v:.0f} steps/s" for k, v in medians.items()))
    write_result(f"behaviour-{machine_id()}", report)


if __name__ == "__main__":
    main()

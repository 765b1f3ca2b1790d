"""The zoo: SAC behaviour policies shipped with vaco, and D4RL's tiers rebuilt from them offline.

A zoo entry is a folder ``vaco/zoo/<env id, lower case>/`` holding ``manifest.json`` (the
provenance: commit, SAC steps and config, seed, and 100-episode returns) and Gaussian actor
snapshots in `vaco.export`'s ``.npz`` format. `build_entry` makes one from a
``vaco data zoo train`` run; `rebuild` records a tier from it, so ``vaco data record
hopper-medium-replay-v5`` needs no training and no network.

How each tier is rebuilt (D4RL, Appendix A.1 of the paper):

- ``random``: uniform actions.
- ``medium`` / ``expert``: the medium / final snapshot, actions sampled from the Gaussian actor
  as SAC samples them while it trains (D4RL's files carry the behaviour's action log-probs, so
  its actions were sampled too).
- ``medium-replay``: D4RL's is the replay buffer up to the medium policy. The buffer itself is
  too large to ship, so it is rebuilt as training made it, in one environment that runs on:
  the first ``learning_starts`` steps with uniform actions, then each stretch of training
  between two shipped snapshots with the later snapshot sampling. Same size, time order and
  episode structure as the buffer; the policy inside a stretch is the one that ends it rather
  than one that changed at every step.
- ``medium-expert``: the medium and expert recordings, one after the other.

The reference scores in every tier's metadata are the manifest's 100-episode averages of the
uniform policy and of the expert snapshot, sampling as in the expert data.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from vaco.checkpoint import read_progress
from vaco.data.dataset import TRANSITION_KEYS, Dataset, DatasetInfo
from vaco.data.scores import D4RL_REFERENCE_SCORES, env_family
from vaco.envs.make import env_sizes
from vaco.errors import VacoError
from vaco.evaluate import evaluate
from vaco.export import NumpyPolicy
from vaco.recording.record import (
    Policy,
    average_return,
    collect,
    make_dataset,
    recorded_info,
    uniform_policy,
)
from vaco.recording.sac import train_sac
from vaco.seeding import Stream, generator

ZOO_DIR = Path(__file__).resolve().parent.parent / "zoo"
ZOO_TIERS = ("random", "medium", "medium-replay", "expert", "medium-expert")
_NAME = re.compile(
    r"(?P<env>[a-z0-9]+)-(?P<tier>medium-replay|medium-expert|random|medium|expert)-v(?P<v>\d+)"
)


def entry_dir(env_id: str, zoo_dir: Path = ZOO_DIR) -> Path:
    return zoo_dir / env_id.lower().replace("/", "_")


def entries(zoo_dir: Path = ZOO_DIR) -> dict[str, dict[str, Any]]:
    """Every entry's manifest, by environment id."""
    found = {}
    for path in sorted(zoo_dir.glob("*/manifest.json")):
        manifest = json.loads(path.read_text())
        found[manifest["env_id"]] = manifest
    return found


def parse_name(name: str, zoo_dir: Path = ZOO_DIR) -> tuple[str, str] | None:
    """``hopper-medium-replay-v5`` -> ``("Hopper-v5", "medium-replay")``; None when the name is
    not of that form (a Gymnasium id). A name of that form for an environment the zoo does not
    have is an error that lists what it has."""
    match = _NAME.fullmatch(name)
    if match is None:
        return None
    wanted = f"{match['env']}-v{match['v']}"
    known = entries(zoo_dir)
    for env_id in known:
        if env_id.lower() == wanted:
            return env_id, match["tier"]
    raise VacoError(
        f"'{name}' names a zoo tier, but the zoo has no policies for {wanted} (it has: "
        f"{', '.join(known) or 'none'}); record a Gymnasium id instead, e.g. "
        "vaco data record ENV_ID --tiers medium --sac-steps N"
    )


def load_entry(env_id: str, zoo_dir: Path = ZOO_DIR) -> dict[str, Any]:
    path = entry_dir(env_id, zoo_dir) / "manifest.json"
    if not path.is_file():
        known = ", ".join(entries(zoo_dir)) or "none"
        raise VacoError(
            f"the zoo has no behaviour policies for {env_id} (it has: {known}); "
            f"train them with: vaco data record {env_id} --tiers ... --sac-steps N"
        )
    manifest: dict[str, Any] = json.loads(path.read_text())
    return manifest


def sampling_policy(policy: NumpyPolicy, rng: np.random.Generator) -> Policy:
    """The Gaussian snapshot acting stochastically, drawing its noise from ``rng``."""
    return lambda obs: policy.sample(obs, rng)


def average_sampled_return(policy: NumpyPolicy, env_id: str, episodes: int, seed: int) -> float:
    return float(
        evaluate(
            sampling_policy(policy, generator(Stream.REFERENCE, seed)), env_id, [seed], episodes
        ).returns.mean()
    )


def rebuild(
    env_id: str,
    tier: str,
    size: int | None = None,
    seed: int = 0,
    n_envs: int = 16,
    zoo_dir: Path = ZOO_DIR,
) -> Dataset:
    """One tier of ``env_id`` from its zoo entry. ``size`` defaults to D4RL's: 1M transitions
    for random, medium and expert (so 2M for medium-expert), and the training steps up to the
    medium snapshot for medium-replay (a different size scales every stretch alike)."""
    if tier not in ZOO_TIERS:
        raise VacoError(f"unknown tier '{tier}'; choose from {', '.join(ZOO_TIERS)}")
    manifest = load_entry(env_id, zoo_dir)
    folder = entry_dir(env_id, zoo_dir)
    _, _, low, high = env_sizes(env_id)

    def snapshot(name: str) -> NumpyPolicy:
        return NumpyPolicy.load(folder / manifest[name]["file"])

    def sampled(name: str, n: int, stream: int) -> dict[str, np.ndarray]:
        return collect(
            sampling_policy(snapshot(name), generator(Stream.ACTION_NOISE, seed, stream)),
            env_id,
            n,
            seed,
            n_envs,
        )

    default = 1_000_000
    part_sizes = None
    if tier == "random":
        arrays = collect(
            uniform_policy(low, high, generator(Stream.ACTION_NOISE, seed)),
            env_id,
            size or default,
            seed,
            n_envs,
        )
    elif tier in ("medium", "expert"):
        arrays = sampled(tier, size or default, 0 if tier == "medium" else 1)
    elif tier == "medium-expert":
        parts = [sampled("medium", size or default, 0), sampled("expert", size or default, 1)]
        arrays = {k: np.concatenate([p[k] for p in parts]) for k in TRANSITION_KEYS}
        part_sizes = [len(p["rewards"]) for p in parts]
    else:
        arrays = _rebuild_replay(manifest, folder, env_id, low, high, size, seed)
    return make_dataset(arrays, tier_info(manifest, tier, seed, part_sizes))


def tier_info(
    manifest: dict[str, Any], tier: str, seed: int, part_sizes: list[int] | None = None
) -> DatasetInfo:
    """A SAC tier's metadata: the zoo entry's provenance and reference scores. A
    medium-expert tier also names its parts in file order (``part_tiers`` and
    ``part_transitions``), so analyses know which rows each behaviour made."""
    medium, expert = manifest["medium"]["step"], manifest["expert"]["step"]
    behaviour = {
        "random": "uniform random actions",
        "medium": f"SAC actor after {medium} steps, actions sampled",
        "expert": f"SAC actor after {expert} steps, actions sampled",
        "medium-expert": f"SAC actors after {medium} and {expert} steps, actions sampled",
        "medium-replay": f"SAC's replay buffer up to step {medium}",
    }[tier]
    extra = {
        "behaviour": behaviour,
        "behaviour_trainer": "vaco.recording.sac",
        "behaviour_commit": manifest["commit"],
        "sac_steps": manifest["sac_steps"],
        "sac_seed": manifest["seed"],
        "seed": seed,
        "reference_episodes": manifest["reference_episodes"],
        "env_spec_version": manifest["env_spec_version"],
    }
    if tier in ("medium", "expert", "medium-expert"):
        extra["medium_step"], extra["expert_step"] = medium, expert
    extra["behaviour_returns"] = behaviour_returns(manifest, tier)
    if tier == "medium-replay":
        extra["up_to_step"] = medium
    if part_sizes is not None:
        extra["part_tiers"], extra["part_transitions"] = ["medium", "expert"], part_sizes
    env_id = manifest["env_id"]
    return recorded_info(
        env_id, tier, manifest["random"]["return"], manifest["expert"]["return"], extra
    )


def behaviour_returns(manifest: dict[str, Any], tier: str) -> dict[str, dict[str, float]]:
    """The 100-episode average returns of the snapshots that act in ``tier``, sampling (as
    they act in the data) and deterministic (their mean action); for medium-replay, the
    medium snapshot that ends the buffer. The random tier's is the uniform policy's."""
    if tier == "random":
        return {"random": {"sampled": float(manifest["random"]["return"])}}
    parts = {"medium-expert": ["medium", "expert"], "medium-replay": ["medium"]}.get(tier, [tier])
    return {
        name: {
            "sampled": float(manifest[name]["return"]),
            "deterministic": float(manifest[name]["return_deterministic"]),
        }
        for name in parts
    }


def _rebuild_replay(
    manifest: dict[str, Any],
    folder: Path,
    env_id: str,
    low: np.ndarray,
    high: np.ndarray,
    size: int | None,
    seed: int,
) -> dict[str, np.ndarray]:
    """One environment running on, as in training, while the acting policy changes at the
    end of each stretch; so episodes cross stretch boundaries just as in the real buffer."""
    stretches = manifest["replay"]
    total = sum(s["steps"] for s in stretches)
    scale = (size or total) / total
    ends = np.cumsum([max(1, round(s["steps"] * scale)) for s in stretches])
    policies = [
        uniform_policy(low, high, generator(Stream.ACTION_NOISE, seed, 50))
        if s["policy"] == "uniform"
        else sampling_policy(
            NumpyPolicy.load(folder / s["policy"]), generator(Stream.ACTION_NOISE, seed, 51 + i)
        )
        for i, s in enumerate(stretches)
    ]
    calls = [0]

    def act(obs: np.ndarray) -> np.ndarray:
        stretch = int(np.searchsorted(ends, calls[0], side="right"))
        calls[0] += 1
        return policies[stretch](obs)

    return collect(act, env_id, int(ends[-1]), seed, n_envs=1)


def _run_record(workdir: Path) -> tuple[list[str], list[tuple[int, float]], dict[str, Any]]:
    """(commits, snapshots, settings) of a ``vaco data zoo train`` run, finished or not; the
    commits are the one it started at and those it was resumed at."""
    run = workdir / "run.json"
    if run.is_file():
        data = json.loads(run.read_text())
        settings = {k: data[k] for k in ("env_id", "steps", "seed", "config")}
        commits = [data["commit"], *data.get("resumed_commits", [])]
        return commits, [(int(a), float(b)) for a, b in data["snapshots"]], settings
    ckpt = workdir / "checkpoint.npz"
    if not ckpt.is_file():
        raise VacoError(f"{workdir}: not a SAC training directory (no run.json or checkpoint.npz)")
    progress = read_progress(ckpt)
    lines = (workdir / "progress.jsonl").read_text().splitlines()
    snaps = [(int(d["step"]), float(d["eval_return"])) for d in map(json.loads, lines)]
    return [progress["commit"], *progress.get("resumed_commits", [])], snaps, progress["settings"]


def build_entry(
    env_id: str,
    workdir: Path,
    zoo_dir: Path = ZOO_DIR,
    upto: int | None = None,
    replay_snapshots: int = 4,
    reference_episodes: int = 100,
    seed: int = 0,
) -> Path:
    """Pick the medium and expert snapshots of a SAC run, measure the reference returns, and
    write the zoo entry (replacing any old one). ``upto`` uses the run as it was at that step."""
    commits, snaps, settings = _run_record(workdir)
    if settings["env_id"] != env_id:
        raise VacoError(f"{workdir} trained {settings['env_id']}, not {env_id}")
    snaps = [s for s in snaps if upto is None or s[0] <= upto]
    if not snaps:
        raise VacoError(f"{workdir}: no snapshot at or before step {upto}")
    _, _, low, high = env_sizes(env_id)
    files = {step: workdir / "snapshots" / f"step{step}.npz" for step, _ in snaps}
    random_return = average_return(
        uniform_policy(low, high, generator(Stream.REFERENCE, seed)),
        env_id,
        reference_episodes,
        seed,
    )
    expert_step, expert_eval = snaps[-1]
    third = random_return + (expert_eval - random_return) / 3.0
    medium_step = next((step for step, ret in snaps if ret >= third), expert_step)
    starts = min(settings["config"]["learning_starts"], medium_step)
    before = [step for step, _ in snaps if starts < step <= medium_step]
    spaced = np.linspace(0, len(before) - 1, max(1, replay_snapshots))
    picks = sorted({before[round(i)] for i in spaced} | {medium_step}) if before else []
    names = {step: "medium.npz" if step == medium_step else f"step{step}.npz" for step in picks}

    def measured(step: int) -> dict[str, Any]:
        policy = NumpyPolicy.load(files[step])
        det = float(evaluate(policy, env_id, [seed], reference_episodes).returns.mean())
        sampled = average_sampled_return(policy, env_id, reference_episodes, seed)
        return {"step": step, "return": sampled, "return_deterministic": det}

    family = env_family(env_id)
    manifest: dict[str, Any] = {
        "env_id": env_id,
        "env_spec_version": gym.spec(env_id).version,
        "trainer": "vaco.recording.sac (vaco data zoo train)",
        "commit": commits[0],
        "resumed_at_commits": sorted(set(commits[1:]) - {commits[0]}),
        "seed": settings["seed"],
        "sac_steps": expert_step,
        "sac_config": settings["config"],
        "reference_episodes": reference_episodes,
        "random": {"return": random_return},
        "medium": {**measured(medium_step), "file": "medium.npz"},
        "expert": {**measured(expert_step), "file": "expert.npz"},
        "replay": [{"policy": "uniform", "steps": starts}]
        + [
            {"policy": names[step], "steps": step - prev}
            for prev, step in zip([starts, *picks[:-1]], picks, strict=True)
        ],
        "training_evals": snaps,
        "d4rl_ref_min_score": D4RL_REFERENCE_SCORES[family][0] if family else None,
        "d4rl_ref_max_score": D4RL_REFERENCE_SCORES[family][1] if family else None,
    }
    final = entry_dir(env_id, zoo_dir)
    zoo_dir.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=zoo_dir))
    tmp.chmod(0o755)
    try:
        shutil.copyfile(files[medium_step], tmp / "medium.npz")
        shutil.copyfile(files[expert_step], tmp / "expert.npz")
        for step in picks[:-1]:
            shutil.copyfile(files[step], tmp / names[step])
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final


def record_sac_tiers(
    env_id: str,
    tiers: list[str],
    size: int,
    seed: int,
    sac_steps: int,
    workdir: Path,
    reference_episodes: int = 100,
    sac_config: Any = None,
    n_envs: int = 8,
    resume: bool = False,
) -> dict[str, Dataset]:
    """D4RL's tiers from one new SAC run: train in ``workdir/behaviour`` (``resume`` continues
    a killed run there), make a zoo entry of it in ``workdir/zoo``, and record the tiers from
    that entry, except ``medium-replay``, which is the run's real replay buffer up to the
    medium snapshot."""
    unknown = [t for t in tiers if t not in ZOO_TIERS]
    if unknown:
        raise VacoError(f"unknown tier(s) {unknown}; choose from {', '.join(ZOO_TIERS)}")
    run_dir, zoo_dir = Path(workdir) / "behaviour", Path(workdir) / "zoo"
    _, buffer = train_sac(env_id, sac_steps, run_dir, seed, sac_config, resume)
    build_entry(env_id, run_dir, zoo_dir, reference_episodes=reference_episodes, seed=seed)
    manifest = load_entry(env_id, zoo_dir)
    out: dict[str, Dataset] = {}
    for tier in sorted(tiers, key=lambda t: t == "medium-expert"):  # medium-expert last
        if tier == "medium-replay":
            replay = {k: v[: manifest["medium"]["step"]].copy() for k, v in buffer.items()}
            if not (replay["terminals"][-1] or replay["timeouts"][-1]):
                replay["timeouts"][-1] = 1.0  # the buffer is cut at the medium snapshot
            out[tier] = make_dataset(replay, tier_info(manifest, tier, seed))
        elif tier == "medium-expert" and "medium" in out and "expert" in out:
            # the same rollouts `rebuild` would make again for medium-expert
            parts = [out["medium"], out["expert"]]
            arrays = {k: np.concatenate([getattr(p, k) for p in parts]) for k in TRANSITION_KEYS}
            sizes = [p.n_transitions for p in parts]
            out[tier] = make_dataset(arrays, tier_info(manifest, tier, seed, sizes))
        else:
            out[tier] = rebuild(env_id, tier, size, seed, n_envs, zoo_dir)
    return {t: out[t] for t in tiers}

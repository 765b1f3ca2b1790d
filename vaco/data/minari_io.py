"""Read Minari datasets by id into vaco's `Dataset`.

Local datasets are looked up under ``MINARI_DATASETS_PATH`` (Minari's default is
``~/.minari/datasets``); a dataset that is not local is downloaded when ``download`` is true
and the machine has network. Minari is an optional extra: ``pip install 'vaco[minari]'``.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np

from vaco.data.dataset import TRANSITION_KEYS, Dataset, DatasetInfo, as_float32
from vaco.data.domains import domain_of
from vaco.envs.make import flatten_observation
from vaco.errors import VacoError


def _minari() -> Any:
    try:
        import minari
    except ImportError as exc:
        raise VacoError("Minari is not installed; run: pip install 'vaco[minari]'") from exc
    return minari


def is_local_minari_id(spec: str) -> bool:
    """True when ``spec`` names a Minari dataset already on this machine."""
    try:
        minari = _minari()
    except VacoError:
        return False
    return spec in minari.list_local_datasets()


def read_minari(dataset_id: str, download: bool = True, env: str | None = None) -> Dataset:
    """Flatten every episode of a Minari dataset into transitions.

    Minari stores ``T + 1`` observations per episode of ``T`` steps: row ``t`` is the state
    before step ``t`` and row ``t + 1`` the state after it, so ``s = obs[:-1]`` and
    ``s' = obs[1:]``. Terminations and truncations map to vaco's terminals and timeouts,
    except where the domain derives terminals from the reward (AntMaze; see
    `vaco.data.domains`). Dict observations are flattened in the domain's order. Values are
    cast to float32. The environment, its keyword arguments and the reference scores come
    from the dataset's metadata (the evaluation env spec when present); ``env`` names the
    evaluation env when the caller chose one, and helps find the domain.
    """
    minari = _minari()
    try:
        ds = minari.load_dataset(dataset_id, download=download)
    except Exception as exc:  # Minari raises several types for a missing or unreachable id
        raise VacoError(
            f"{dataset_id}: could not load Minari dataset ({type(exc).__name__}: {exc}); "
            "check the id with `minari list local` / `minari list remote`, or your network"
        ) from exc
    info = _info(dataset_id, ds)
    domain = domain_of(env, info.env_id, dataset_id)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in TRANSITION_KEYS}
    starts, count = [], 0
    for ep in ds.iterate_episodes():
        obs = ep.observations
        if isinstance(obs, dict):
            obs = flatten_observation(obs, domain.obs_keys, dataset_id, batched=True)
        if not isinstance(obs, np.ndarray):
            raise VacoError(
                f"{dataset_id}: observations are a {type(obs).__name__}, not an array; "
                "vaco supports Box and dict-of-Box observation spaces"
            )
        t = len(ep.actions)
        if t == 0:
            continue
        starts.append(count)
        count += t
        parts["observations"].append(as_float32(dataset_id, "observations", obs[:-1]))
        parts["next_observations"].append(as_float32(dataset_id, "next_observations", obs[1:]))
        parts["actions"].append(as_float32(dataset_id, "actions", ep.actions))
        parts["rewards"].append(as_float32(dataset_id, "rewards", ep.rewards))
        ends = np.asarray(ep.rewards) > 0 if domain.terminals_from_reward else ep.terminations
        parts["terminals"].append(as_float32(dataset_id, "terminals", ends))
        parts["timeouts"].append(as_float32(dataset_id, "timeouts", ep.truncations))
    if not starts:
        raise VacoError(f"{dataset_id}: the Minari dataset has no steps; record some episodes")
    arrays = {k: np.concatenate(v) for k, v in parts.items()}
    arrays["timeouts"] = np.where(arrays["terminals"] > 0, 0.0, arrays["timeouts"]).astype(
        np.float32
    )
    extra = {**info.extra, "domain": domain.name, "obs_keys": domain.obs_keys}
    return Dataset(
        **arrays,
        episode_starts=np.asarray(starts, np.int64),
        info=dataclasses.replace(info, extra=extra),
    )


def _env_spec(value: Any) -> dict[str, Any] | None:
    """``{"id", "kwargs", "max_episode_steps"}`` of a stored env spec (Minari keeps the JSON
    that `recover_environment` rebuilds), or None."""
    if isinstance(value, str):
        try:
            spec = json.loads(value)
        except ValueError:
            return None
    elif value is not None:
        spec = {k: getattr(value, k, None) for k in ("id", "kwargs", "max_episode_steps")}
    else:
        return None
    if not isinstance(spec, dict) or not spec.get("id"):
        return None
    return {
        "id": str(spec["id"]),
        "kwargs": dict(spec.get("kwargs") or {}),
        "max_episode_steps": spec.get("max_episode_steps"),
    }


def _info(dataset_id: str, ds: Any) -> DatasetInfo:
    meta = dict(ds.storage.metadata)
    eval_env = _env_spec(meta.get("eval_env_spec")) or _env_spec(meta.get("env_spec"))
    env_id = None if eval_env is None else eval_env["id"]
    ref_min, ref_max = meta.get("ref_min_score"), meta.get("ref_max_score")
    return DatasetInfo(
        name=dataset_id,
        env_id=env_id,
        ref_min_score=None if ref_min is None else float(ref_min),
        ref_max_score=None if ref_max is None else float(ref_max),
        tier=None,
        source="minari",
        extra={
            "algorithm_name": meta.get("algorithm_name"),
            "minari_version": meta.get("minari_version"),
            "eval_env": eval_env,
        },
    )


def minari_id(env_id: str, tier: str) -> str:
    """``vaco/<env name>/<tier>-v0``: Minari's namespace/env/dataset-version form."""
    name = env_id.split("/")[-1].split("-v")[0].lower()
    return f"vaco/{name}/{tier}-v0"


def write_minari(dataset: Dataset, dataset_id: str) -> str:
    """Store ``dataset`` as a local Minari dataset (under ``MINARI_DATASETS_PATH``).

    Each episode becomes one Minari episode with ``T + 1`` observations (its states, then the
    last next state). Reference scores and the environment id go into Minari's metadata.
    """
    minari = _minari()
    from minari.data_collector import EpisodeBuffer

    if dataset.info.env_id is None:
        raise VacoError(f"{dataset.info.name}: a Minari dataset needs an environment id")
    if dataset_id in minari.list_local_datasets():
        raise VacoError(
            f"Minari dataset {dataset_id} already exists; delete it with `minari delete {dataset_id}`"
        )
    ends = np.append(dataset.episode_starts[1:], dataset.n_transitions)
    buffers = []
    for i, (start, end) in enumerate(zip(dataset.episode_starts, ends, strict=True)):
        obs = np.concatenate(
            [dataset.observations[start:end], dataset.next_observations[end - 1 : end]]
        )
        buffers.append(
            EpisodeBuffer(
                id=i,
                observations=obs,
                actions=dataset.actions[start:end],
                rewards=list(dataset.rewards[start:end].astype(float)),
                terminations=list(dataset.terminals[start:end] > 0),
                truncations=list(dataset.timeouts[start:end] > 0),
            )
        )
    minari.create_dataset_from_buffers(
        dataset_id=dataset_id,
        buffer=buffers,
        env=dataset.info.env_id,
        eval_env=dataset.info.env_id,
        algorithm_name=str(dataset.info.extra.get("behaviour", "vaco")),
        ref_min_score=dataset.info.ref_min_score,
        ref_max_score=dataset.info.ref_max_score,
        description=f"vaco-recorded {dataset.info.tier} tier of {dataset.info.env_id}",
        author="vaco",
        author_email="unknown",
        code_permalink="unknown",
    )
    return dataset_id

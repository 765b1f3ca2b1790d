"""AntMaze, Adroit and Kitchen: datasets recorded here with Minari's DataCollector in the real
gymnasium-robotics environments, in the layout of Minari's D4RL ports (`vaco.recording.ports`),
read back, trained on (every algorithm in some domain) and evaluated in the real environments."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path

import h5py
import minari
import numpy as np
import pytest
import yaml
from conftest import TINY, write_d4rl_file

from vaco.algos import field_names
from vaco.data import Preprocessing, load_dataset, read_hdf5
from vaco.data.domains import ANTMAZE_EVAL_MAPS, DOMAINS, domain_of
from vaco.envs.make import EvalEnv, env_sizes, flatten_observation, make_env
from vaco.errors import VacoError
from vaco.evaluate import EnvPool, Episodes, evaluate
from vaco.loop.parallel import worker_spec
from vaco.loop.run import Run, RunConfig, RunDir, stored_run
from vaco.loop.train import train
from vaco.recording.ports import minari_directory, record_port

PORTS = {
    "antmaze": ("antmaze-umaze", "vacotest/antmaze/umaze-v1"),
    "adroit": ("pen", "vacotest/pen/human-v2"),
    "kitchen": ("kitchen-mixed", "vacotest/kitchen/mixed-v2"),
}
EPISODES, STEPS = 4, 25
ONE_PER_CLASS = ["bc", "td3", "td3bc", "iql", "cql", "bc-awr", "vaco"]
SPREAD = {"antmaze": ["bc"], "adroit": ["td3bc", "cql"], "kitchen": ["td3"]}
"""The algorithms a domain trains besides those its defaults reach (`trained_in`), spread so
that every one of ONE_PER_CLASS trains in some real environment."""


def trained_in(domain: str) -> list[str]:
    """Every algorithm whose config has a field the domain sets (those combinations are
    the domain's own), then the domain's share of the rest."""
    own = set(DOMAINS[domain].algo_defaults)
    reached = [a for a in ONE_PER_CLASS if own & field_names(a)]
    return reached + [a for a in SPREAD[domain] if a not in reached]


@pytest.fixture(scope="module")
def ports(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """One small port dataset per domain, in a Minari directory of its own."""
    with minari_directory(tmp_path_factory.mktemp("minari")):
        yield {
            domain: record_port(task, dataset_id, EPISODES, STEPS, seed=0)
            for domain, (task, dataset_id) in PORTS.items()
        }


def _episodes(dataset_id: str) -> list[minari.EpisodeData]:
    return list(minari.load_dataset(dataset_id).iterate_episodes())


def test_domains_from_names() -> None:
    assert domain_of("D4RL/antmaze/large-play-v1").name == "antmaze"
    assert domain_of("AntMaze_Medium_Diverse_GR-v4").name == "antmaze"
    assert domain_of("D4RL/pen/human-v2").name == "adroit"
    assert domain_of("AdroitHandRelocate-v1").name == "adroit"
    assert domain_of("D4RL/kitchen/mixed-v2").name == "kitchen"
    assert domain_of("FrankaKitchen-v1").name == "kitchen"
    assert domain_of("Hopper-v5").name == "locomotion"
    assert domain_of("InvertedPendulum-v5").name == "generic"
    assert domain_of("projectile-medium-expert").name == "projectile"
    assert domain_of("vaco/Projectile-v0").name == "projectile"


def test_nested_dict_observations_flatten_in_key_then_sorted_order() -> None:
    obs = {"b": np.array([1.0, 2.0]), "a": {"y": np.array([3.0]), "x": np.array([4.0, 5.0])}}
    np.testing.assert_array_equal(flatten_observation(obs, ("b", "a"), "t"), [1, 2, 4, 5, 3])
    with pytest.raises(VacoError, match="lack"):
        flatten_observation(obs, ("c",), "t")
    with pytest.raises(VacoError, match="no flattening order"):
        flatten_observation(obs, None, "t")


def test_antmaze_port_reads_as_d4rl_layout(ports: dict[str, str]) -> None:
    ds = load_dataset(ports["antmaze"])
    assert ds.obs_dim == 29 and ds.act_dim == 8
    assert ds.info.extra["obs_keys"] == ("achieved_goal", "observation")
    episodes = _episodes(ports["antmaze"])
    # The flattened observation is D4RL's: qpos (x, y first) then qvel, as the port's infos.
    d4rl = np.concatenate(
        [np.concatenate([ep.infos["qpos"], ep.infos["qvel"]], axis=1)[:-1] for ep in episodes]
    )
    np.testing.assert_allclose(ds.observations, d4rl, atol=1e-6)
    # Terminal exactly where the sparse reward is 1; episodes end at truncations only.
    assert (ds.rewards > 0).sum() > 0
    np.testing.assert_array_equal(ds.terminals, (ds.rewards > 0).astype(np.float32))
    assert not any(np.any(ep.terminations) for ep in episodes)
    assert ds.n_episodes == EPISODES
    np.testing.assert_array_equal(ds.episode_lengths, [STEPS] * EPISODES)
    eval_env = ds.info.extra["eval_env"]
    assert eval_env["id"] == "AntMaze_UMaze-v4"
    assert eval_env["kwargs"]["maze_map"] == ANTMAZE_EVAL_MAPS["umaze"]


def test_adroit_and_kitchen_ports_read_back(ports: dict[str, str]) -> None:
    pen = load_dataset(ports["adroit"])
    assert (pen.obs_dim, pen.act_dim) == (45, 24)
    assert pen.info.extra["obs_keys"] is None
    kitchen = load_dataset(ports["kitchen"])
    assert (kitchen.obs_dim, kitchen.act_dim) == (59, 9)
    episodes = _episodes(ports["kitchen"])
    assert isinstance(episodes[0].observations["desired_goal"], dict)  # the port's nesting
    stored = np.concatenate([ep.observations["observation"][:-1] for ep in episodes])
    np.testing.assert_allclose(kitchen.observations, stored, atol=1e-6)
    assert set(episodes[0].infos) == {"ctrl"}
    for ds in (pen, kitchen):
        np.testing.assert_array_equal(ds.terminals, np.concatenate([e.terminations for e in (
            _episodes(ds.info.name))]).astype(np.float32))  # fmt: skip


def test_per_domain_conventions_resolve_into_the_run(ports: dict[str, str]) -> None:
    ant = Run(RunConfig(algo="iql", dataset=ports["antmaze"], options=dict(TINY)))
    assert ant.eval_episodes == 100
    assert (ant.config.expectile, ant.config.beta) == (0.9, 10.0)  # type: ignore[attr-defined]
    assert ant.prep.reward_shift == -1.0 and ant.ref == (0.0, 1.0)
    assert ant.eval_env is not None and ant.eval_env.kwargs["continuing_task"] is False
    own = Run(RunConfig(algo="iql", dataset=ports["antmaze"], options={"expectile": 0.8}))
    assert own.config.expectile == 0.8  # type: ignore[attr-defined]  # the run's own wins
    kitchen = Run(RunConfig(algo="vaco", dataset=ports["kitchen"], options=dict(TINY)))
    assert kitchen.eval_episodes == 10 and kitchen.ref == (0.0, 4.0)
    assert kitchen.eval_env is not None and kitchen.eval_env.max_episode_steps == 280
    assert kitchen.eval_env.kwargs["terminate_on_tasks_completed"] is True
    assert kitchen.prep.reward_mode == "none"
    pen = Run(RunConfig(algo="td3bc", dataset=ports["adroit"], options=dict(TINY)))
    assert pen.eval_episodes == 10 and pen.domain.paper_seeds == 3
    # IQL's policy dropout on Adroit and Kitchen; algorithms without the field ignore it
    for domain in ("adroit", "kitchen"):
        iql = Run(RunConfig(algo="iql", dataset=ports[domain], options=dict(TINY)))
        assert iql.config.policy_dropout == 0.1  # type: ignore[attr-defined]
    assert "policy_dropout" not in kitchen.domain_options
    assert ant.config.policy_dropout == 0.0  # type: ignore[attr-defined]


def test_vaco_values_states_on_locomotion_and_keeps_the_paper_path_elsewhere(
    ports: dict[str, str], tmp_path: Path
) -> None:
    hopper = tmp_path / "hopper_medium-v2.hdf5"
    write_d4rl_file(hopper, [6, 5], timeout_eps={1}, obs_dim=11, act_dim=3)

    def resolved(name: str, algo: str, dataset: str, **options: object) -> object:
        run = Run(RunConfig(algo=algo, dataset=dataset, options={**TINY, **options}))
        return getattr(run.config, name)

    def outer_states(algo: str, dataset: str, **options: object) -> object:
        return resolved("outer_states", algo, dataset, **options)

    assert outer_states("vaco", str(hopper)) == "weighted"  # the locomotion domain's default
    assert outer_states("vaco-alg2", str(hopper)) == "weighted"
    assert outer_states("vaco-paper", str(hopper)) == "data"  # a variant's preset wins
    assert outer_states("vaco", str(hopper), outer_states="data") == "data"  # the run's own too
    assert outer_states("vaco", ports["kitchen"]) == "data"
    assert outer_states("vaco", "projectile") == "data"
    # the toy adds the action term; a variant's preset and the run's own option win
    assert resolved("action_term", "vaco", "projectile") == 1.0
    assert resolved("action_term", "vaco-paper", "projectile") == 0.0
    assert resolved("action_term", "vaco", "projectile", action_term=0.5) == 0.5
    # locomotion's VACO family defaults (vaco-awr5): every variant but a preset's own fields,
    # and no other algorithm, even one whose config has the field
    assert resolved("meta_prior", "vaco", str(hopper)) == "awr"
    assert resolved("meta_prior", "vaco-no-q", str(hopper)) == "awr"
    assert resolved("meta_prior", "vaco-paper", str(hopper)) == "none"
    assert resolved("meta_prior", "vaco", "projectile") == "none"
    assert resolved("meta_prior_max", "vaco", str(hopper)) == 5.0
    assert resolved("meta_prior_max", "vaco", "projectile") == 100.0
    assert resolved("meta_prior_max", "vaco", str(hopper), meta_prior_max=100.0) == 100.0
    assert resolved("meta_use_advantage", "vaco-paper", str(hopper)) is False
    assert resolved("action_term", "vaco", str(hopper)) == 0.0
    assert resolved("action_term", "vaco", str(hopper), meta_prior="none", action_term=1.0) == 1.0
    assert resolved("policy_lr_schedule", "vaco", str(hopper)) == "cosine"
    assert resolved("policy_lr_schedule", "vaco-paper", str(hopper)) == "constant"
    assert resolved("policy_lr_schedule", "vaco", "projectile") == "constant"
    assert resolved("policy_lr_schedule", "iql", str(hopper)) == "constant"
    assert resolved("policy_lr_schedule", "bc", str(hopper)) == "constant"


def test_locomotion_standardises_states_for_every_algorithm(tmp_path: Path) -> None:
    hopper = tmp_path / "hopper_medium-v2.hdf5"
    write_d4rl_file(hopper, [6, 5], timeout_eps={1}, obs_dim=11, act_dim=3)
    for algo in ("bc", "iql", "vaco", "td3bc", "cql"):
        run = Run(RunConfig(algo=algo, dataset=str(hopper), options=dict(TINY)))
        assert run.config.normalize_states, algo
        obs = run.dataset.observations
        np.testing.assert_allclose(run.prep.obs_mean, obs.mean(axis=0), rtol=1e-5, atol=1e-6)
    raw = Run(
        RunConfig(algo="bc", dataset=str(hopper), options={**TINY, "normalize_states": False})
    )
    assert not raw.config.normalize_states and set(raw.prep.obs_std) == {1.0}
    assert not Run(
        RunConfig(algo="bc", dataset="projectile", options=dict(TINY))
    ).config.normalize_states


def test_every_algorithm_trains_in_some_real_env() -> None:
    assert sorted({a for d in PORTS for a in trained_in(d)}) == sorted(ONE_PER_CLASS)
    # the domain defaults reach IQL everywhere, and VACO through AntMaze's expectile
    assert {"iql", "bc-awr"} <= set(trained_in("kitchen")) and "vaco" in trained_in("antmaze")


@pytest.mark.parametrize("domain", list(PORTS))
def test_algorithms_train_and_evaluate_in_the_real_env(
    ports: dict[str, str], domain: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Kitchen's 280-step evaluation limit (checked above) at the recording's length, so
    # that its evaluations stay fast.
    monkeypatch.setitem(
        DOMAINS, "kitchen", dataclasses.replace(DOMAINS["kitchen"], eval_max_steps=STEPS)
    )
    for algo in trained_in(domain):
        out = tmp_path / algo
        config = RunConfig(
            algo=algo,
            dataset=ports[domain],
            seeds=(0,),
            steps=2,
            chunk=2,
            eval_episodes=1,
            options=dict(TINY),
            tensorboard=False,
            parallel="vmap",
        )
        result = train(config, out, progress_bar=False)
        assert result.domain == domain, algo
        assert result.score_mean is not None and np.isfinite(result.score_mean), algo
        assert result.success_metric == ("tasks" if domain == "kitchen" else "success")
        assert result.success_mean is not None
        assert 0.0 <= result.success_mean <= (4.0 if domain == "kitchen" else 1.0)
        stored = yaml.safe_load((out / "config.yaml").read_text())
        assert stored["domain"]["name"] == domain


def test_a_stored_run_keeps_the_domain_defaults_it_started_with(
    ports: dict[str, str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = RunDir(tmp_path / "run")
    out.root.mkdir()
    started = Run(RunConfig(algo="iql", dataset=ports["kitchen"], options=dict(TINY)))
    started.write_files(out)
    spec = worker_spec(started, out, [0])  # what a worker process is started from
    # the domain table changes after the run started (a new vaco version, say)
    changed = {"beta": 2.0, "policy_dropout": 0.3}
    monkeypatch.setitem(
        DOMAINS, "kitchen", dataclasses.replace(DOMAINS["kitchen"], algo_defaults=changed)
    )
    resumed = stored_run(out)
    assert resumed.config.policy_dropout == 0.1  # type: ignore[attr-defined]
    assert resumed.config.beta == 0.5  # type: ignore[attr-defined]
    worker = Run(
        RunConfig.from_dict(spec["run"]),
        Preprocessing.from_dict(spec["preprocessing"]),
        spec["domain_options"],
    )
    assert worker.config.policy_dropout == 0.1  # type: ignore[attr-defined]
    fresh = Run(RunConfig(algo="iql", dataset=ports["kitchen"], options=dict(TINY)))
    assert fresh.config.policy_dropout == 0.3  # type: ignore[attr-defined]


@pytest.mark.parametrize("domain", [*PORTS, "locomotion"])
def test_reused_environments_give_the_episodes_of_fresh_ones(
    ports: dict[str, str], domain: str
) -> None:
    if domain == "locomotion":
        spec = EvalEnv("Hopper-v5", max_episode_steps=STEPS)
    else:
        run = Run(RunConfig(algo="bc", dataset=ports[domain], options=dict(TINY)))
        assert run.eval_env is not None
        spec = dataclasses.replace(run.eval_env, max_episode_steps=STEPS)
    obs_dim, act_dim, _, _ = env_sizes(spec)
    weights = np.random.default_rng(0).standard_normal((obs_dim, act_dim)) / np.sqrt(obs_dim)

    def run_episodes(pool: EnvPool | None) -> tuple[Episodes, np.ndarray]:
        seen: list[np.ndarray] = []

        def policy(obs: np.ndarray) -> np.ndarray:  # a fixed policy that reacts to the state
            seen.append(obs.copy())
            return np.tanh(obs @ weights).astype(np.float32)

        return evaluate(policy, spec, [0, 1], 2, pool=pool), np.stack(seen)

    fresh, fresh_obs = run_episodes(None)
    pool = EnvPool()
    first = run_episodes(pool)
    made = [id(env) for env in pool.take(spec, 4)]
    again = run_episodes(pool)
    assert [id(env) for env in pool.take(spec, 4)] == made  # the same four, not new ones
    pool.close()
    for got, got_obs in (first, again):
        np.testing.assert_array_equal(got_obs, fresh_obs)  # every state of every episode
        np.testing.assert_array_equal(got.returns, fresh.returns)
        np.testing.assert_array_equal(got.lengths, fresh.lengths)
        if fresh.success is not None:
            assert got.success is not None
            np.testing.assert_array_equal(got.success, fresh.success)
    assert len(fresh_obs) > 2 and not np.array_equal(fresh_obs[0], fresh_obs[-1])
    # the policy is called once per step the longest episode lasts
    assert fresh.lengths.max() == len(fresh_obs) and 1 <= fresh.lengths.min() <= STEPS
    assert not np.array_equal(fresh_obs[0, 0, 0], fresh_obs[0, 1, 1])  # episodes differ


def test_d4rl_antmaze_file_bootstraps_through_goal_rows(
    ports: dict[str, str], tmp_path: Path
) -> None:
    """A D4RL-layout AntMaze file (no next_observations, terminals where the reward is 1)
    keeps each goal row inside its trajectory and gets its evaluation env from its name."""
    source = load_dataset(ports["antmaze"])
    last = np.append(source.episode_starts[1:], source.n_transitions) - 1
    timeouts = np.zeros(source.n_transitions, bool)
    timeouts[last] = True
    path = tmp_path / "antmaze-umaze-v2.hdf5"
    with h5py.File(path, "w") as f:
        f["observations"] = source.observations
        f["actions"] = source.actions
        f["rewards"] = source.rewards
        f["terminals"] = source.rewards > 0
        f["timeouts"] = timeouts
    ds = read_hdf5(path)
    assert ds.info.env_id == "AntMaze_UMaze-v4"
    assert ds.info.extra["obs_keys"] == ("achieved_goal", "observation")
    assert ds.info.extra["eval_env"]["kwargs"]["maze_map"] == ANTMAZE_EVAL_MAPS["umaze"]
    # A truncated episode loses its last row (its successor was never stored), unless that
    # row is a goal row (terminal, so it needs none); goal rows inside a trajectory continue
    # into the next row.
    goal_ends = int((source.rewards[last] > 0).sum())
    assert ds.n_transitions == source.n_transitions - EPISODES + goal_ends
    assert ds.n_episodes == EPISODES
    inner = np.ones(ds.n_transitions - 1, bool)
    inner[ds.episode_starts[1:] - 1] = False
    np.testing.assert_allclose(ds.next_observations[:-1][inner], ds.observations[1:][inner])
    assert ds.terminals.sum() > 0
    run = Run(RunConfig(algo="bc", dataset=str(path), options=dict(TINY)))
    assert run.eval_env is not None and run.eval_env.obs_keys == ("achieved_goal", "observation")
    assert run.eval_env.kwargs["continuing_task"] is False and run.ref == (0.0, 1.0)


def test_missing_robotics_extra_is_one_clear_line(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    import gymnasium as gym

    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    monkeypatch.setattr(gym, "registry", {})
    with pytest.raises(VacoError, match=r"pip install 'vaco\[robotics\]'"):
        make_env("AntMaze_UMaze-v4")


def test_maze_envs_leave_no_model_files_behind() -> None:
    """gymnasium-robotics writes every maze env's model to a new ant_maze*.xml in the temp
    folder; vaco removes it once the env is built (the suite used to leave 28 behind)."""
    import tempfile

    folder = Path(tempfile.gettempdir())
    before = set(folder.glob("ant_maze*.xml"))
    env = make_env("AntMaze_UMaze-v5")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
    assert set(folder.glob("ant_maze*.xml")) <= before

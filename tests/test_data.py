"""Dataset layer: readers on files in the real layouts, validation, scores, the projectile toy."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import write_d4rl_file

from vaco.cli import main
from vaco.data import (
    D4RL_REFERENCE_SCORES,
    DatasetInfo,
    fit_preprocessing,
    load_dataset,
    normalized_score,
    read_hdf5,
    read_minari,
    reference_scores,
    write_hdf5,
)
from vaco.data.dataset import TRANSITION_KEYS
from vaco.data.scores import env_family
from vaco.envs import projectile
from vaco.errors import VacoError


def test_d4rl_without_next_observations_shifts_within_episodes(d4rl_file: Path) -> None:
    ds = read_hdf5(d4rl_file)
    # Episodes: 4 steps (terminal), 3 steps (timeout: last row dropped), 5 steps (terminal).
    assert ds.n_transitions == 4 + 2 + 5
    assert list(ds.episode_lengths) == [4, 2, 5]
    assert list(ds.episode_starts) == [0, 4, 6]
    # s' is the next row of the same episode: obs encode 100 * episode + t.
    assert np.allclose(ds.next_observations[:3, 0], [1, 2, 3])
    assert np.allclose(ds.next_observations[4:6, 0], [101, 102])
    # Terminal rows stay, with their own state as a never-used successor.
    assert ds.terminals[3] == 1 and ds.next_observations[3, 0] == 3
    # The timed-out episode's new last row is flagged as the cut.
    assert ds.timeouts[5] == 1 and ds.terminals[5] == 0
    assert not np.any((ds.next_observations[:, 0] // 100) != (ds.observations[:, 0] // 100))
    assert np.allclose(ds.episode_returns, [4.0, 4.0, 15.0])


def test_d4rl_with_next_observations_keeps_every_row(tmp_path: Path) -> None:
    path = tmp_path / "walker2d_medium_replay-v2.hdf5"
    raw = write_d4rl_file(path, [3, 4, 2], timeout_eps={0}, next_obs=True)
    ds = read_hdf5(path)
    assert ds.n_transitions == 9
    assert np.array_equal(ds.next_observations, raw["next_observations"])
    assert list(ds.episode_starts) == [0, 3, 7]
    assert ds.timeouts.sum() == 1 and ds.terminals.sum() == 2
    assert reference_scores(ds.info) == D4RL_REFERENCE_SCORES["walker2d"]


def test_d4rl_float64_is_cast_and_unfinished_tail_dropped(tmp_path: Path) -> None:
    path = tmp_path / "data.hdf5"
    # The last episode neither terminates nor times out: the file just ends.
    raw = write_d4rl_file(path, [3, 3], timeout_eps=set(), dtype=np.float64)
    with h5py.File(path, "r+") as f:
        terms = f["terminals"][()]
        terms[-1] = False
        del f["terminals"]
        f.create_dataset("terminals", data=terms)
    ds = read_hdf5(path)
    assert ds.observations.dtype == np.float32 and ds.rewards.dtype == np.float32
    assert ds.n_transitions == 5
    assert raw["observations"].dtype == np.float64


def test_writer_roundtrip_keeps_metadata(tmp_path: Path, d4rl_file: Path) -> None:
    ds = read_hdf5(d4rl_file)
    info = DatasetInfo(
        name="x",
        env_id="Hopper-v5",
        ref_min_score=-1.0,
        ref_max_score=9.0,
        tier="medium",
        source="vaco",
        extra={"policy": "sac", "seed": 3},
    )
    out = write_hdf5(ds.replace(info=info), tmp_path / "sub" / "rec.hdf5")
    back = read_hdf5(out)
    assert (
        back.info.source == "vaco"
        and back.info.env_id == "Hopper-v5"
        and back.info.tier == "medium"
    )
    assert reference_scores(back.info) == (-1.0, 9.0)
    assert back.info.extra["policy"] == "sac" and back.info.extra["seed"] == 3
    for key in TRANSITION_KEYS:
        assert np.array_equal(getattr(back, key), getattr(ds, key)), key
    assert list(back.episode_starts) == list(ds.episode_starts)
    assert not list(out.parent.glob(".*tmp"))


def test_minari_dataset_recorded_with_data_collector(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    minari = pytest.importorskip("minari")
    import gymnasium as gym

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    env = minari.DataCollector(gym.make("InvertedPendulum-v5"))
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(120):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    created = env.create_dataset(
        dataset_id="vacotest/pendulum-random-v0",
        eval_env="InvertedPendulum-v5",
        ref_min_score=1.0,
        ref_max_score=1000.0,
        algorithm_name="random",
    )
    ds = read_minari("vacotest/pendulum-random-v0", download=False)
    assert ds.n_transitions == created.total_steps
    assert ds.n_episodes == created.total_episodes
    assert ds.observations.dtype == np.float32
    assert ds.info.env_id == "InvertedPendulum-v5"
    assert (ds.info.ref_min_score, ds.info.ref_max_score) == (1.0, 1000.0)
    first = next(iter(created.iterate_episodes()))
    t = len(first.actions)
    assert np.allclose(ds.observations[:t], first.observations[:-1])
    assert np.allclose(ds.next_observations[:t], first.observations[1:])
    assert ds.terminals[:t].sum() == first.terminations.sum()
    # Also through the generic SPEC resolution and the CLI.
    assert load_dataset("vacotest/pendulum-random-v0").n_transitions == ds.n_transitions
    env.close()


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        ("missing_file", "no such file"),
        ("not_hdf5", "not an hdf5 file"),
        ("missing_key", "missing key 'rewards'"),
        ("mismatched", "has 7 rows"),
        ("bad_ndim", "expected 2 dimension"),
        ("nan", "NaN or inf"),
        ("empty", "empty"),
    ],
)
def test_bad_inputs_give_one_line_errors(
    tmp_path: Path, mutate: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.hdf5"
    if mutate == "not_hdf5":
        path.write_text("hello")
    elif mutate != "missing_file":
        write_d4rl_file(path, [4, 4], timeout_eps=set())
        with h5py.File(path, "r+") as f:
            if mutate == "missing_key":
                del f["rewards"]
            elif mutate == "mismatched":
                data = f["rewards"][()][:7]
                del f["rewards"]
                f.create_dataset("rewards", data=data)
            elif mutate == "bad_ndim":
                data = f["observations"][()].reshape(8, 3, 1)
                del f["observations"]
                f.create_dataset("observations", data=data)
            elif mutate == "nan":
                f["observations"][2, 1] = np.nan
            elif mutate == "empty":
                for key in list(f.keys()):
                    if isinstance(f[key], h5py.Dataset):
                        shape = (0,) + f[key].shape[1:]
                        dtype = f[key].dtype
                        del f[key]
                        f.create_dataset(key, shape=shape, dtype=dtype)
    with pytest.raises(VacoError, match=message):
        read_hdf5(path)
    assert main(["data", "info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and message.split("'")[0] in err


def test_env_size_mismatch_is_reported(tmp_path: Path) -> None:
    from vaco.loop.run import RunConfig
    from vaco.loop.train import train

    path = tmp_path / "hopper.hdf5"
    write_d4rl_file(path, [4, 4], timeout_eps=set(), obs_dim=3)
    with pytest.raises(VacoError, match="obs/act sizes 3/2 but environment Hopper-v5 has 11/3"):
        train(
            RunConfig(algo="bc", dataset=str(path), env="Hopper-v5"),
            tmp_path / "run",
            progress_bar=False,
        )
    assert not (tmp_path / "run" / "checkpoint.npz").exists()


def test_data_info_json(d4rl_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["data", "info", str(d4rl_file), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["transitions"] == 11 and info["episodes"] == 3 and info["obs_dim"] == 3
    assert (info["ref_min_score"], info["ref_max_score"]) == D4RL_REFERENCE_SCORES["hopper"]
    assert info["return_max"] == 15.0


def test_preprocessing_by_hand(d4rl_file: Path) -> None:
    ds = read_hdf5(d4rl_file)
    prep = fit_preprocessing(ds, normalize_states=True, reward_mode="auto")
    assert prep.reward_mode == "locomotion"  # hopper, matched from the file name
    assert prep.reward_scale == pytest.approx(1000.0 / (15.0 - 4.0))
    obs = ds.observations[:, 0].astype(np.float64)
    assert prep.obs_mean[0] == pytest.approx(obs.mean(), rel=1e-6)
    assert prep.obs_std[0] == pytest.approx(obs.std() + 1e-3, rel=1e-5)
    out = prep.apply(ds)
    assert np.allclose(out.observations.mean(axis=0), 0.0, atol=1e-5)
    assert np.allclose(out.rewards, ds.rewards * 1000.0 / 11.0)
    antmaze = fit_preprocessing(
        ds.replace(info=DatasetInfo(name="antmaze-umaze-v2")), False, "auto"
    )
    assert antmaze.reward_mode == "antmaze" and antmaze.transform_rewards(np.array([1.0]))[0] == 0.0
    none = fit_preprocessing(ds.replace(info=DatasetInfo(name="projectile")), False, "auto")
    assert none.reward_mode == "none" and none.obs_std == [1.0] * 3
    bounded = fit_preprocessing(ds, False, "none", (np.array([-3.0, 0.0]), np.array([3.0, 1.0])))
    assert np.allclose(bounded.unit_actions(np.array([[1.5, 0.25]])), [[0.5, -0.5]])
    assert np.allclose(bounded.env_actions(np.array([[0.5, -0.5]])), [[1.5, 0.25]])


def test_normalized_score_by_hand() -> None:
    ref = D4RL_REFERENCE_SCORES["hopper"]
    assert normalized_score(3234.3, ref) == pytest.approx(100.0)
    assert normalized_score(-20.272305, ref) == pytest.approx(0.0)
    assert normalized_score(1607.01385, ref) == pytest.approx(50.0, rel=1e-6)
    assert reference_scores(DatasetInfo(name="x"), (0.0, 2.0)) == (0.0, 2.0)
    assert reference_scores(DatasetInfo(name="x", ref_min_score=1.0, ref_max_score=3.0)) == (
        1.0,
        3.0,
    )
    assert reference_scores(DatasetInfo(name="unknown-thing")) is None
    assert env_family("InvertedPendulum-v5") is None
    assert env_family("AntMaze_UMaze-v4") == "antmaze" and env_family("Ant-v5") == "ant"
    assert env_family("mujoco/halfcheetah/expert-v0") == "halfcheetah"
    assert env_family("AdroitHandPen-v1") == "pen"


def test_projectile_physics_against_closed_form() -> None:
    h = np.array([0.0, 2.0, 10.0])
    best = projectile.optimal_angle(h)
    assert best[0] == pytest.approx(np.pi / 4)
    assert projectile.optimal_distance(0.0) == pytest.approx(100.0 / 9.81)
    # The closed-form optimum beats a dense grid search, and matches it.
    grid = np.linspace(0, np.pi / 2, 200001)
    for height, angle in zip(h, best, strict=True):
        d = projectile.distance(height, grid)
        assert grid[np.argmax(d)] == pytest.approx(angle, abs=1e-4)
        assert d.max() == pytest.approx(float(projectile.optimal_distance(height)), rel=1e-9)
    # Simulated flight: integrate the trajectory with a small time step.
    height, angle, dt = 2.0, 0.6, 1e-5
    x, y, vx, vy = 0.0, height, 10 * np.cos(angle), 10 * np.sin(angle)
    while y > 0:
        x, y, vy = x + vx * dt, y + vy * dt - 0.5 * 9.81 * dt**2, vy - 9.81 * dt
    assert x == pytest.approx(float(projectile.distance(height, angle)), abs=1e-3)
    heights = np.linspace(0, 10, 100001)
    assert projectile.mean_optimal_distance() == pytest.approx(
        projectile.optimal_distance(heights).mean(), rel=1e-6
    )


def test_projectile_env_and_dataset() -> None:
    import gymnasium as gym

    env = gym.make(projectile.PROJECTILE_ENV_ID)
    obs, _ = env.reset(seed=0, options={"height": 2.0})
    assert obs.shape == (1,) and obs[0] == 2.0
    a = projectile.action_from_angle(projectile.optimal_angle(2.0))
    _, reward, terminated, truncated, _ = env.step(np.array([a], np.float32))
    assert terminated and not truncated
    assert reward == pytest.approx(float(projectile.optimal_distance(2.0)), rel=1e-5)
    ds = load_dataset("projectile")
    assert ds.n_transitions == 2000 and ds.n_episodes == 2000
    assert len(np.unique(ds.observations)) == 500
    assert ds.actions.min() >= -1 and ds.actions.max() <= 1
    angles = projectile.angle_from_action(ds.actions[:, 0])
    assert np.allclose(
        ds.rewards, projectile.distance(ds.observations[:, 0], angles), rtol=1e-4, atol=1e-4
    )
    assert ds.info.env_id == projectile.PROJECTILE_ENV_ID


def test_record_random_tier_roundtrip(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [
        "data",
        "record",
        "InvertedPendulum-v5",
        "--size",
        "400",
        "--reference-episodes",
        "5",
        "--no-minari",
    ]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = (tmp_path / d / "InvertedPendulum-v5-random.hdf5" for d in "ab")
    ds = read_hdf5(a)
    assert (
        ds.n_transitions == 400
        and ds.info.tier == "random"
        and ds.info.env_id == "InvertedPendulum-v5"
    )
    assert ds.info.ref_min_score is not None and ds.info.ref_max_score is None
    from importlib import metadata

    # the simulator it was recorded with, which a run's dataset.json carries on
    recorded_with = ds.info.extra["recorded_with"]
    assert (
        recorded_with["mujoco"]
        == metadata.version("mujoco")
        == ds.summary()["recorded_with"]["mujoco"]
    )
    # Every episode ends in exactly one terminal or timeout, and s' continues within it.
    ends = np.append(ds.episode_starts[1:], ds.n_transitions) - 1
    assert np.all((ds.terminals[ends] + ds.timeouts[ends]) == 1)
    inner = np.setdiff1d(np.arange(ds.n_transitions - 1), ends)
    assert np.array_equal(ds.next_observations[inner], ds.observations[inner + 1])
    assert ds.timeouts.sum() >= 1  # the data budget cut the unfinished episodes
    # Same seed, same data.
    other = read_hdf5(b)
    for key in TRANSITION_KEYS:
        assert np.array_equal(getattr(ds, key), getattr(other, key))

    def record(*flags: str) -> int:
        return main(["data", "record", "InvertedPendulum-v5", *flags, "--out", str(tmp_path)])

    assert record("--tiers", "expertish") == 2
    assert "unknown tier(s) ['expertish']" in capsys.readouterr().err
    assert record("--tiers", "mine", "--policy", str(tmp_path / "none.npz")) == 2
    assert "no such policy file" in capsys.readouterr().err
    import jax
    import jax.numpy as jnp

    from vaco.export import export_policy
    from vaco.nets import Policy

    params = Policy((8, 8), 2).init(jax.random.PRNGKey(0), jnp.zeros((1, 3)))
    wrong = export_policy(
        tmp_path / "wrong.npz", params, np.zeros(3), np.ones(3), -np.ones(2), np.ones(2)
    )
    assert record("--tiers", "mine", "--policy", str(wrong)) == 2
    assert "sizes do not match InvertedPendulum-v5" in capsys.readouterr().err


def test_record_sac_tiers_tiny(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    tiers = "random,medium,medium-replay,expert,medium-expert"
    args = [
        "data",
        "record",
        "Pendulum-v1",
        "--tiers",
        tiers,
        "--size",
        "400",
        "--sac-steps",
        "600",
        "--sac-hidden",
        "16",
        "--reference-episodes",
        "2",
        "--out",
        str(tmp_path / "d"),
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Minari dataset vaco/pendulum/medium-expert-v0" in out
    sets = {t: read_hdf5(tmp_path / "d" / f"Pendulum-v1-{t}.hdf5") for t in tiers.split(",")}
    assert sets["medium-expert"].n_transitions == 800
    for key in TRANSITION_KEYS:
        both = np.concatenate([getattr(sets[t], key) for t in ("medium", "expert")])
        assert np.array_equal(getattr(sets["medium-expert"], key), both)
    assert sets["medium-replay"].info.extra["up_to_step"] == sets["medium-replay"].n_transitions
    for t, ds in sets.items():
        assert (
            ds.info.tier == t
            and ds.info.ref_min_score is not None
            and ds.info.ref_max_score is not None
        )
        assert ds.info.extra["sac_steps"] == 600
        ends = np.append(ds.episode_starts[1:], ds.n_transitions) - 1
        assert np.all((ds.terminals[ends] + ds.timeouts[ends]) == 1)
        back = read_minari(f"vaco/pendulum/{t}-v0", download=False)
        assert back.n_transitions == ds.n_transitions and np.allclose(
            back.observations, ds.observations
        )
        assert (back.info.ref_min_score, back.info.ref_max_score) == (
            ds.info.ref_min_score,
            ds.info.ref_max_score,
        )
    assert len(list((tmp_path / "d" / "behaviour" / "snapshots").glob("step*.npz"))) >= 2


def test_filter_keeps_the_best_episodes_whole(
    tmp_path: Path, d4rl_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "best.hdf5"  # returns 4, 4 and 15 over episodes of 4, 2 and 5 steps
    assert main(["data", "filter", str(d4rl_file), str(out), "--best", "0.67"]) == 0
    assert "next_observations continue 1.0000" in capsys.readouterr().out
    kept = read_hdf5(out)  # the tie at the cut keeps the earlier episode
    assert kept.episode_returns.tolist() == [4.0, 15.0] and kept.episode_lengths.tolist() == [4, 5]
    assert kept.observations[:, 0].tolist() == [0, 1, 2, 3, 200, 201, 202, 203, 204]
    assert kept.next_observations[:3, 0].tolist() == [1, 2, 3]
    assert kept.terminals.nonzero()[0].tolist() == [3, 8]
    assert kept.info.extra["best_episodes"] == {"fraction": 0.67, "episodes": 2, "of": 3}
    assert (
        main(["data", "filter", str(d4rl_file), str(tmp_path / "one.hdf5"), "--best", "0.1"]) == 0
    )
    assert read_hdf5(tmp_path / "one.hdf5").episode_returns.tolist() == [15.0]
    for args, message in [
        (["--best", "0"], "must be in (0, 1]"),
        (["--best", "0.5", "--", str(tmp_path / "x.npz")], "must be an .hdf5 file"),
    ]:
        target = [] if "--" in args else [str(tmp_path / "bad.hdf5")]
        assert main(["data", "filter", str(d4rl_file), *target, *args]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    assert not (tmp_path / "bad.hdf5").exists() and not (tmp_path / "x.npz").exists()

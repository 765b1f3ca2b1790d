"""V-D4RL's pixel datasets: both file layouts, frame stacks by index, checks and errors."""

from __future__ import annotations

import json
import os
from collections import deque
from pathlib import Path

import jax
import numpy as np
import pytest
from conftest import blob_episode, write_vd4rl_hdf5, write_vd4rl_npz

from vaco.cli import main
from vaco.data.pixels import PixelDataset
from vaco.data.sampling import pixel_device_arrays, sample_pixel_batch
from vaco.data.sources import load_any
from vaco.data.vd4rl import read_vd4rl
from vaco.errors import VacoError

ROWS = (9, 7, 12)  # real episodes have 501 rows; the readers must not assume it


def episodes(size: int, rows: tuple[int, ...] = ROWS, seed: int = 0) -> list[dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [blob_episode(rng, n, size) for n in rows]


def drqbc_stacks(frames_per_episode: list[np.ndarray], stack: int = 3) -> list[np.ndarray]:
    """Every row's stacked observation the way DrQ+BC's loader builds it: a deque filled with
    the first frame, then each row's frame appended (channels first, stacked on axis 0)."""
    out = []
    for frames in frames_per_episode:
        window: deque[np.ndarray] = deque([frames[0]] * stack, maxlen=stack)
        rows = [np.concatenate(window, axis=0)]
        for frame in frames[1:]:
            window.append(frame)
            rows.append(np.concatenate(window, axis=0))
        out.append(np.stack(rows))
    return out


def check_against_rows(ds: PixelDataset, eps: list[dict[str, np.ndarray]]) -> None:
    """Transition t of each episode: row t's stack -> row t + 1's, with row t + 1's action."""
    chw = [e["image"].transpose(0, 3, 1, 2) for e in eps]
    stacks = drqbc_stacks(chw)
    obs = np.concatenate([s[:-1] for s in stacks])
    nxt = np.concatenate([s[1:] for s in stacks])
    rows = np.arange(ds.n_transitions)
    assert ds.n_transitions == sum(len(e["action"]) - 1 for e in eps)
    np.testing.assert_array_equal(ds.observations(rows), obs)
    np.testing.assert_array_equal(ds.next_observations(rows), nxt)
    np.testing.assert_array_equal(ds.actions, np.concatenate([e["action"][1:] for e in eps]))
    np.testing.assert_array_equal(ds.rewards, np.concatenate([e["reward"][1:] for e in eps]))
    np.testing.assert_allclose(ds.episode_returns, [e["reward"][1:].sum() for e in eps], rtol=1e-6)
    assert ds.timeouts.sum() == len(eps) and ds.terminals.sum() == 0
    assert len(ds.frames) == sum(len(e["action"]) for e in eps)  # each frame stored once


def test_npz_episodes_64px(tmp_path: Path) -> None:
    eps = episodes(64)
    folder = tmp_path / "main" / "walker_walk" / "medium" / "64px"
    write_vd4rl_npz(folder, eps)
    ds = read_vd4rl(folder)
    check_against_rows(ds, eps)
    assert ds.obs_shape == (9, 64, 64) and ds.frames.dtype == np.uint8
    assert ds.info.env_id == "dm_control/walker-walk-v0" and ds.info.tier == "medium"
    assert ds.info.extra["layout"] == "64px npz" and ds.info.extra["action_repeat"] == 2


def test_hdf5_shards_84px(tmp_path: Path) -> None:
    eps = episodes(84, rows=(9, 7, 12, 5))
    tier = tmp_path / "main" / "cheetah_run" / "medium_replay"
    write_vd4rl_hdf5(tier / "84px" / "0.hdf5", eps[:3])
    write_vd4rl_hdf5(tier / "84px" / "1.hdf5", eps[3:])
    write_vd4rl_npz(tier / "64px", episodes(64, rows=(4,)))
    ds = read_vd4rl(tier)  # the tier folder reads its 84px shards
    check_against_rows(ds, eps)
    assert ds.obs_shape == (9, 84, 84) and ds.info.tier == "medium-replay"
    assert ds.info.env_id == "dm_control/cheetah-run-v0"
    assert ds.frames.nbytes == len(ds.frames) * 3 * 84 * 84


def test_compiled_sampler_stacks_by_index(tmp_path: Path) -> None:
    eps = episodes(84)
    write_vd4rl_hdf5(tmp_path / "84px" / "0.hdf5", eps)
    ds = read_vd4rl(tmp_path / "84px")
    data = pixel_device_arrays(ds)
    sample = jax.jit(sample_pixel_batch, static_argnums=(2, 3))
    batch = sample(data, jax.random.key(0), 64, ds.stack)
    idx = np.asarray(jax.random.randint(jax.random.key(0), (64,), 0, ds.n_transitions))
    assert batch.observations.dtype == np.uint8 and batch.observations.shape == (64, 9, 84, 84)
    np.testing.assert_array_equal(np.asarray(batch.observations), ds.observations(idx))
    np.testing.assert_array_equal(np.asarray(batch.next_observations), ds.next_observations(idx))
    np.testing.assert_array_equal(np.asarray(batch.actions), ds.actions[idx])
    assert {0, 8} & set(idx.tolist())  # a first transition (its stack repeats frame 0) is drawn


def test_checks_pass_on_coherent_frames_and_fail_when_shuffled(tmp_path: Path) -> None:
    from vaco.data.checks import sanity_report

    eps = episodes(64, rows=(120, 120, 120, 120))
    write_vd4rl_npz(tmp_path / "ok", eps)
    report = sanity_report(read_vd4rl(tmp_path / "ok"))
    assert report["ok"], report
    shuffled = [dict(e) for e in eps]
    rng = np.random.default_rng(1)
    for e in shuffled:
        e["image"] = e["image"][rng.permutation(len(e["image"]))]
    write_vd4rl_npz(tmp_path / "bad", shuffled)
    bad = sanity_report(read_vd4rl(tmp_path / "bad"))
    # measured: coherent 0.75 and R^2 0.65; shuffled within episodes 0.10 and 0.03
    assert not bad["ok"] and bad["frame_coherence"] < 0.3 and bad["action_r2_linear"] < 0.05


def test_data_info_on_a_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "main" / "walker_walk" / "expert" / "84px"
    write_vd4rl_hdf5(folder / "0.hdf5", episodes(84, rows=(60, 60)))
    assert main(["data", "info", str(folder), "--check", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["transitions"] == 118 and info["obs_shape"] == "9x84x84"
    assert info["tier"] == "expert" and info["ref_max_score"] == 1000.0
    assert {"check_frame_coherence", "check_action_r2_linear", "check_ok"} <= set(info)
    assert isinstance(load_any(str(folder)), PixelDataset)
    # its 2-dimensional actions do not fit walker-walk's 6: one line, before training
    assert main(["train", "--dataset", str(folder), "--steps", "2", "--quiet"]) == 2
    assert "63504/2 but environment vaco/DMCPixels-v0 has 63504/6" in capsys.readouterr().err


def test_missing_and_empty_folders(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty" / "84px").mkdir(parents=True)
    assert main(["data", "info", str(tmp_path / "empty" / "84px")]) == 2
    assert "holds no V-D4RL episodes (*.npz) or shards (*.hdf5)" in capsys.readouterr().err
    assert main(["data", "info", str(tmp_path / "absent" / "84px")]) == 2
    assert "no such folder" in capsys.readouterr().err


def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.mark.parametrize("layout", ["npz", "hdf5", "hdf5-cut-episode", "npz-missing-key"])
def test_broken_files_name_the_file(
    tmp_path: Path, layout: str, capsys: pytest.CaptureFixture[str]
) -> None:
    eps = episodes(64)
    if layout.startswith("npz"):
        paths = write_vd4rl_npz(tmp_path / "64px", eps)
        broken = paths[1]
        if layout == "npz":
            truncate(broken)
        else:
            with np.load(broken) as npz:
                arrays = {k: npz[k] for k in npz.files if k != "reward"}
            np.savez_compressed(broken, **arrays)
        folder = tmp_path / "64px"
    else:
        broken = write_vd4rl_hdf5(tmp_path / "84px" / "1.hdf5", eps)
        write_vd4rl_hdf5(tmp_path / "84px" / "0.hdf5", eps[:1])
        if layout == "hdf5":
            truncate(broken)
        else:
            import h5py

            with h5py.File(broken, "a") as f:
                step = f["step_type"][()]
                step[len(eps[0]["action"]) - 1] = 1  # the first episode never ends
                f["step_type"][...] = step
        folder = tmp_path / "84px"
    with pytest.raises(VacoError, match=broken.name):
        read_vd4rl(folder)
    assert main(["data", "info", str(folder)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and broken.name in err and "Traceback" not in err


def _renders() -> str | None:
    """Why a DeepMind Control frame cannot be rendered here, or None when it can."""
    try:
        import dm_control  # noqa: F401
    except ImportError:
        return "dm_control is not installed (pip install 'vaco[pixels]')"
    from vaco.envs.dmc import BACKENDS, working_backends

    if not working_backends(("egl",)):
        return f"no MuJoCo GL backend renders here (tried egl of {', '.join(BACKENDS)})"
    return None


def test_rendered_dmc_step() -> None:
    reason = _renders()
    if reason:
        pytest.skip(reason)
    from vaco.envs.dmc import PixelEnv

    env = PixelEnv("walker_walk", seed=0)
    try:
        first, _ = env.reset(seed=0)
        obs, reward, terminated, truncated, _ = env.step(np.zeros(env.action_dim))
    finally:
        env.close()
    assert first.shape == obs.shape == (9, 84, 84) and obs.dtype == np.uint8
    np.testing.assert_array_equal(first[:3], first[6:])  # the first frame, repeated
    np.testing.assert_array_equal(obs[:6], first[3:])  # the stack moved on by one frame
    assert 0.0 <= reward <= 2.0 and not terminated and not truncated  # 2 repeats, each <= 1
    assert obs.std() > 0  # a picture, not a blank buffer


def test_a_failing_gl_backend_is_one_line_that_names_the_others(tmp_path: Path) -> None:
    import subprocess
    import sys

    reason = _renders()
    if reason:
        pytest.skip(reason)
    from vaco.envs.dmc import working_backends

    if working_backends(("osmesa",)):
        pytest.skip("OSMesa renders here, so it cannot stand for a failing backend")
    # a user's shell, not this process (whose dm_control set PYOPENGL_PLATFORM for egl)
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["MUJOCO_GL"] = "osmesa"
    args = ["data", "record", "walker_walk", "--pixels", "16", "--size", "5"]
    done = subprocess.run(
        [sys.executable, "-m", "vaco.cli", *args, "--out", str(tmp_path / "out")],
        env=env,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()  # no tracebacks from the failed GL context
    assert "rendering failed with MUJOCO_GL=osmesa" in line
    assert "tried egl, osmesa, glfw" in line and "set MUJOCO_GL=egl" in line
    assert not (tmp_path / "out").exists()


def test_pixels_and_robotics_extras_install_together() -> None:
    """The installed MuJoCo, dm_control and gymnasium-robotics meet both extras' pins (the
    dev extra installs both, so a conflict between them shows here)."""
    from importlib import metadata

    from packaging.requirements import Requirement

    pins = [Requirement(r) for r in metadata.requires("vaco") or []]
    wanted = [
        r
        for r in pins
        if r.marker and any(r.marker.evaluate({"extra": e}) for e in ("pixels", "robotics"))
    ]
    assert {r.name for r in wanted} >= {"dm-control", "mujoco", "gymnasium-robotics"}
    for req in wanted:
        try:
            installed = metadata.version(req.name)
        except metadata.PackageNotFoundError:
            pytest.skip(f"{req.name} is not installed (pip install -e '.[dev]')")
        assert req.specifier.contains(installed), f"{req.name} {installed} breaks {req}"


def test_record_a_random_pixel_tier(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    reason = _renders()
    if reason:
        pytest.skip(reason)
    args = ["data", "record", "walker_walk", "--pixels", "16", "--size", "20", "--seed", "3"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    folder = tmp_path / "walker_walk" / "random" / "16px"
    assert "frames cohere" in capsys.readouterr().out
    ds = read_vd4rl(folder)  # one episode, cut at 20 actions, in V-D4RL's layout
    assert ds.n_transitions == 20 and ds.obs_shape == (9, 16, 16) and ds.info.tier == "random"
    assert ds.info.extra["recorded"]["seed"] == 3 and ds.timeouts[-1] == 1.0
    assert main([*args, "--policy", "p.npz", "--out", str(tmp_path / "p")]) == 2
    assert "drop --policy" in capsys.readouterr().err
    assert main([*args, "--tiers", "good", "--out", str(tmp_path / "g")]) == 2
    assert "unknown pixel tier" in capsys.readouterr().err
    assert not (tmp_path / "g").exists() and not (tmp_path / "p").exists()


def test_state_env_sees_the_pixel_env_s_state() -> None:
    """vaco/dmc-TASK-v0 steps the task as PixelEnv does, observing the flattened state."""
    reason = _renders()
    if reason:
        pytest.skip(reason)
    from vaco.envs import state_env_id
    from vaco.envs.dmc import PixelEnv
    from vaco.envs.make import make_env

    states, pixels = make_env(state_env_id("cartpole_balance")), PixelEnv("cartpole_balance", 16)
    try:
        s, _ = states.reset(seed=5)
        pixels.reset(seed=5)
        np.testing.assert_array_equal(s, pixels.state())
        assert s.shape == states.observation_space.shape == (5,) and s.dtype == np.float32
        for a in np.linspace(-1, 1, 7):
            s, r, term, trunc, _ = states.step(np.array([a], np.float32))
            _, r_px, *_ = pixels.step(np.array([a], np.float32))
            np.testing.assert_array_equal(s, pixels.state())
            assert r == r_px and 0.0 <= r <= 2.0 and not (term or trunc)  # 2 repeats
    finally:
        states.close()
        pixels.close()


def test_record_medium_and_expert_pixel_tiers_from_a_state_sac(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A tiny SAC on cartpole's states gives the medium and expert snapshots; their tiers,
    and medium-expert (their episodes, in order), are frames with the returns beside them."""
    reason = _renders()
    if reason:
        pytest.skip(reason)
    from vaco.cli import print_recorded
    from vaco.recording.pixels import record_pixel_sac_tiers
    from vaco.recording.sac import SACConfig

    sac = SACConfig(hidden=16, learning_starts=256, snapshot_every=300, eval_episodes=1)
    tiers = ["medium", "expert", "medium-expert"]
    folders = record_pixel_sac_tiers(
        "cartpole_balance",
        tiers,
        tmp_path,
        1,
        16,
        sac_steps=600,
        reference_episodes=1,
        sac_config=sac,
        max_steps=15,
    )
    print_recorded(folders["medium"], read_vd4rl(folders["medium"]))
    out = capsys.readouterr().out
    assert "behaviour medium:" in out and "deterministic" in out and "frames cohere" in out
    read = {
        t: read_vd4rl(tmp_path / "cartpole_balance" / t / "16px")
        for t in ("medium", "expert", "medium_expert")
    }
    manifest = json.loads(next((tmp_path / "behaviour").rglob("manifest.json")).read_text())
    for tier in ("medium", "expert"):
        ds = read[tier]
        assert ds.n_transitions == 15 and ds.info.tier == tier
        assert ds.info.extra["behaviour_returns"][tier]["sampled"] == manifest[tier]["return"]
        assert (
            f"after {manifest[tier]['step']} steps" in ds.info.extra["recorded"]["behaviour"][tier]
        )
    both = read["medium_expert"]
    assert both.n_transitions == 30 and set(both.info.extra["behaviour_returns"]) == {
        "medium",
        "expert",
    }
    np.testing.assert_array_equal(both.actions[:15], read["medium"].actions)
    np.testing.assert_array_equal(both.actions[15:], read["expert"].actions)


PIXEL_ALGOS = ("bc", "td3bc", "iql", "vaco")
TINY_PIXELS = {"hidden": 32, "batch_size": 32, "pixel_filters": 8, "pixel_features": 16}
LOSSES = {"bc": "bc_loss", "td3bc": "critic_loss", "iql": "critic_loss", "vaco": "critic_loss"}


@pytest.fixture(scope="module")
def recorded_pixels(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny walker-walk tier that vaco records: 24px frames, episodes cut at 40 actions,
    a fixed policy of the state (which the frames show, so BC has something to fit) plus
    noise."""
    reason = _renders()
    if reason:
        pytest.skip(reason)
    from vaco.recording.pixels import record_pixel_tier

    weights = np.random.default_rng(0).normal(0, 0.5, (6, 24))

    def policy(state: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return np.tanh(weights @ state) + rng.normal(0, 0.05, 6)

    out = tmp_path_factory.mktemp("pixels")
    return record_pixel_tier(
        "walker_walk", "scripted", out, 3, size=24, policy=policy, max_steps=40
    )


@pytest.mark.parametrize("algo", PIXEL_ALGOS)
def test_every_pixel_algorithm_learns_and_evaluates(
    recorded_pixels: Path, tmp_path: Path, algo: str
) -> None:
    from vaco.loop.run import RunConfig
    from vaco.loop.train import train

    config = RunConfig(
        algo=algo,
        dataset=str(recorded_pixels),
        seeds=(0,),
        steps=60,
        chunk=2,  # a CPU pixel chunk is unrolled: short chunks compile fast
        eval_episodes=1,
        options=dict(TINY_PIXELS),
        tensorboard=False,
        parallel="vmap",
    )
    result = train(config, tmp_path / algo, progress_bar=False)
    rows = [
        json.loads(line) for line in (tmp_path / algo / "metrics.jsonl").read_text().splitlines()
    ]
    losses = [
        r[f"{phase}/{LOSSES[algo]}"]
        for r in rows
        for phase in ("train", "value")
        if f"{phase}/{LOSSES[algo]}" in r
    ]
    assert losses[-1] < losses[0], losses
    assert any(k.endswith("/encoder_loss") for r in rows for k in r)
    assert np.isfinite(result.per_seed[0].final.ret)  # 40 actions from pixels
    assert (
        json.loads((tmp_path / algo / "dataset.json").read_text())["env_id"] == "vaco/DMCPixels-v0"
    )


def test_pixel_rewards_stay_raw_even_for_hopper(tmp_path: Path) -> None:
    """dm_control's hopper is not D4RL's Hopper: no IQL locomotion scaling on pixels."""
    from vaco.data.preprocess import fit_preprocessing

    folder = tmp_path / "main" / "hopper_hop" / "medium" / "64px"
    write_vd4rl_npz(folder, episodes(64, rows=(5, 6)))
    ds = read_vd4rl(folder)
    assert ds.info.env_id == "dm_control/hopper-hop-v0"
    prep = fit_preprocessing(ds, normalize_states=True, reward_mode="auto")
    assert prep.reward_mode == "none" and prep.obs_mean == []

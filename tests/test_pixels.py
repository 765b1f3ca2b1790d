"""V-D4RL's pixel datasets: both file layouts, frame stacks by index, checks and errors."""

from __future__ import annotations

import json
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
    # the state-based algorithms refuse it in one line
    assert main(["train", "--dataset", str(folder), "--steps", "2"]) == 2
    assert "pixel dataset" in capsys.readouterr().err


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

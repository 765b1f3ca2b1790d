"""SAC behaviour policies and the zoo: resumable training, zoo entries, tiers rebuilt offline."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from vaco.checkpoint import read_progress
from vaco.cli import main
from vaco.data import read_hdf5
from vaco.data.checks import sanity_report
from vaco.errors import VacoError
from vaco.recording import zoo
from vaco.recording.sac import SACConfig, train_sac

TINY = SACConfig(
    hidden=16, learning_starts=300, snapshot_every=250, checkpoint_every=400, eval_episodes=2
)
ENV = "Pendulum-v1"  # 200-step episodes that only time out


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = tmp_path_factory.mktemp("sac") / "run"
    train_sac(ENV, 1500, run, 0, TINY)
    return run


@pytest.fixture(scope="module")
def tiny_zoo(tiny_run: Path) -> Path:
    zoo_dir = tiny_run.parent / "zoo"
    zoo.build_entry(ENV, tiny_run, zoo_dir, replay_snapshots=3, reference_episodes=3)
    return zoo_dir


def test_sac_resume_matches_uninterrupted(tiny_run: Path, tmp_path: Path) -> None:
    # The finished run left its last checkpoint (between episodes) behind: resuming from it
    # must give the same buffer and the same final snapshot as the run that never stopped.
    resumed = tmp_path / "resumed"
    resumed.mkdir()
    for name in ("checkpoint.npz", "progress.jsonl"):
        shutil.copyfile(tiny_run / name, resumed / name)
    assert 0 < read_progress(resumed / "checkpoint.npz")["t"] < 1500
    _, buffer = train_sac(ENV, 1500, resumed, 0, TINY, resume=True)
    done = read_progress(tiny_run / "checkpoint.npz")["t"]
    first, again = (np.load(d / "snapshots" / "step1500.npz") for d in (tiny_run, resumed))
    assert all(np.array_equal(first[k], again[k]) for k in first.files)
    original = json.loads((tiny_run / "run.json").read_text())
    assert json.loads((resumed / "run.json").read_text())["snapshots"] == original["snapshots"]
    assert buffer["observations"][done:].any()


def test_sac_resumed_to_more_steps_matches_a_longer_run(tiny_run: Path, tmp_path: Path) -> None:
    longer, extended = tmp_path / "longer", tmp_path / "extended"
    train_sac(ENV, 1750, longer, 0, TINY)
    extended.mkdir()
    for name in ("checkpoint.npz", "progress.jsonl"):
        shutil.copyfile(tiny_run / name, extended / name)
    train_sac(ENV, 1750, extended, 0, TINY, resume=True)
    first, again = (np.load(d / "snapshots" / "step1750.npz") for d in (longer, extended))
    assert all(np.array_equal(first[k], again[k]) for k in first.files)
    evals = [
        [(d["step"], d["eval_return"]) for d in map(json.loads, f.read_text().splitlines())]
        for f in (longer / "progress.jsonl", extended / "progress.jsonl")
    ]
    assert evals[0] == evals[1] and [s for s, _ in evals[0]] == list(range(250, 1751, 250))


def test_resume_refuses_other_settings(tiny_run: Path, tmp_path: Path) -> None:
    (tmp_path / "r").mkdir()
    shutil.copyfile(tiny_run / "checkpoint.npz", tmp_path / "r" / "checkpoint.npz")
    with pytest.raises(VacoError, match="other settings"):
        train_sac(ENV, 1500, tmp_path / "r", 1, TINY, resume=True)


def test_zoo_entry_records_provenance(tiny_zoo: Path) -> None:
    manifest = zoo.load_entry(ENV, tiny_zoo)
    assert manifest["sac_steps"] == 1500 and manifest["seed"] == 0
    assert len(manifest["commit"]) >= 40 or manifest["commit"] == "unknown"
    assert manifest["medium"]["step"] <= manifest["expert"]["step"] == 1500
    assert sum(s["steps"] for s in manifest["replay"]) == manifest["medium"]["step"]
    assert manifest["replay"][0] == {"policy": "uniform", "steps": 300}
    for part in manifest["replay"][1:]:
        assert (tiny_zoo / "pendulum-v1" / part["policy"]).is_file()
    third = (
        manifest["random"]["return"]
        + (manifest["training_evals"][-1][1] - manifest["random"]["return"]) / 3
    )
    evals = dict(map(tuple, manifest["training_evals"]))
    assert evals[manifest["medium"]["step"]] >= third or manifest["medium"]["step"] == 1500


def test_rebuilt_tiers_carry_the_entry_and_its_reference_scores(tiny_zoo: Path) -> None:
    manifest = zoo.load_entry(ENV, tiny_zoo)
    sets = {t: zoo.rebuild(ENV, t, 600, 0, 4, tiny_zoo) for t in zoo.ZOO_TIERS}
    for tier, ds in sets.items():
        assert ds.info.tier == tier and ds.info.env_id == ENV
        assert ds.info.ref_min_score == manifest["random"]["return"]
        assert ds.info.ref_max_score == manifest["expert"]["return"]
        assert ds.info.extra["behaviour_commit"] == manifest["commit"]
        assert ds.info.extra["transitions"] == ds.n_transitions
        assert ds.info.extra["episodes"] == len(ds.episode_starts)
        ends = np.append(ds.episode_starts[1:], ds.n_transitions) - 1
        assert np.all(ds.timeouts[ends] == 1) and not ds.terminals.any()
    assert sets["medium-expert"].n_transitions == 1200
    for key in ("observations", "actions"):
        both = np.concatenate([getattr(sets["medium"], key), getattr(sets["expert"], key)])
        assert np.array_equal(getattr(sets["medium-expert"], key), both)
    # Sampled, not deterministic: the expert's actions differ from its mean action.
    from vaco.export import NumpyPolicy

    expert = NumpyPolicy.load(tiny_zoo / "pendulum-v1" / "expert.npz")
    assert not np.allclose(expert(sets["expert"].observations), sets["expert"].actions)
    # medium-replay runs one environment on, like the buffer: full episodes but the last.
    replay = zoo.rebuild(ENV, "medium-replay", None, 0, 4, tiny_zoo)
    assert replay.n_transitions == manifest["medium"]["step"]
    assert set(replay.episode_lengths[:-1]) <= {200}


def test_zoo_names() -> None:
    assert zoo.parse_name("hopper-medium-replay-v5") == ("Hopper-v5", "medium-replay")
    assert zoo.parse_name("halfcheetah-expert-v5") == ("HalfCheetah-v5", "expert")
    assert zoo.parse_name("Hopper-v5") is None
    with pytest.raises(VacoError, match="zoo has no policies for ant-v5"):
        zoo.parse_name("ant-medium-v5")


def test_shipped_zoo_has_the_locomotion_policies(capsys: pytest.CaptureFixture[str]) -> None:
    shipped = zoo.entries()
    assert {"Hopper-v5", "HalfCheetah-v5", "Walker2d-v5"} <= set(shipped)
    total = 0
    for env_id, manifest in shipped.items():
        folder = zoo.entry_dir(env_id)
        total += sum(f.stat().st_size for f in folder.iterdir())
        assert manifest["reference_episodes"] == 100 and manifest["sac_steps"] >= 100_000
        assert manifest["expert"]["return"] > manifest["medium"]["return"]
        assert manifest["medium"]["return"] > manifest["random"]["return"]
        for part in manifest["replay"][1:]:
            assert (folder / part["policy"]).is_file()
    assert total < 8_000_000
    assert main(["data", "zoo", "list"]) == 0
    listed = capsys.readouterr().out
    assert all(env_id in listed for env_id in shipped)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_rebuild_from_the_shipped_zoo_is_byte_identical(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["data", "record", "hopper-medium-expert-v5", "--size", "300", "--no-minari"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    printed = capsys.readouterr().out
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = (tmp_path / d / "Hopper-v5-medium-expert.hdf5" for d in "ab")
    assert _sha(a) == _sha(b)
    ds = read_hdf5(a)
    manifest = zoo.load_entry("Hopper-v5")
    assert ds.n_transitions == 600 and ds.info.tier == "medium-expert"
    assert ds.info.ref_max_score == manifest["expert"]["return"]
    assert ds.info.extra["expert_step"] == manifest["expert"]["step"] == manifest["sac_steps"]
    assert ds.info.extra["episodes"] == len(ds.episode_starts)
    # The tier records its behaviours' returns, sampled and deterministic, and prints them
    # beside the checks, which it passes.
    for part in ("medium", "expert"):
        returns = ds.info.extra["behaviour_returns"][part]
        assert returns == {
            "sampled": manifest[part]["return"],
            "deterministic": manifest[part]["return_deterministic"],
        }
        assert f"behaviour {part}: average return sampled {returns['sampled']:.1f}" in printed
    report = sanity_report(ds)
    assert report["next_obs_continuity"] == 1.0 and report["action_r2_linear"] > 0.05
    assert "checks: next_observations continue 1.0000" in printed
    # Another seed, and this time also as a Minari dataset, read back by Minari itself.
    pytest.importorskip("minari")
    import minari

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main([*args[:-1], "--seed", "1", "--out", str(tmp_path / "c")]) == 0
    assert _sha(tmp_path / "c" / "Hopper-v5-medium-expert.hdf5") != _sha(a)
    episodes = list(minari.load_dataset("vaco/hopper/medium-expert-v0").iterate_episodes())
    assert sum(len(e.rewards) for e in episodes) == 600


def test_sac_log_probability_by_hand() -> None:
    """``log pi(a|s)`` of the squashed Gaussian against the textbook density in float64, with
    the tanh correction written as ``2 (log 2 - u - softplus(-2u))`` (so not the code's own
    ``log(1 - tanh(u)^2 + 1e-6)``)."""
    import jax
    import jax.numpy as jnp

    from vaco.recording.sac import sample_action

    mean = jnp.array([[0.3, -1.2], [0.0, 0.5]])
    log_std = jnp.array([[-0.5, 0.2], [-1.0, 0.0]])
    key = jax.random.PRNGKey(3)
    a, logp = sample_action(mean, log_std, key)
    eps = np.asarray(jax.random.normal(key, mean.shape), np.float64)
    m, ls = np.asarray(mean, np.float64), np.asarray(log_std, np.float64)
    u = m + np.exp(ls) * eps
    gaussian = np.sum(-0.5 * eps**2 - ls - 0.5 * np.log(2 * np.pi), axis=-1)
    correction = np.sum(2 * (np.log(2) - u - np.logaddexp(0, -2 * u)), axis=-1)
    assert np.allclose(np.asarray(a), np.tanh(u), atol=1e-6)
    assert np.allclose(np.asarray(logp), gaussian - correction, atol=1e-4)


def test_record_and_zoo_train_build_the_same_sac_config() -> None:
    config = SACConfig.for_steps(1_000_000, hidden=64)
    assert (config.learning_starts, config.snapshot_every, config.hidden) == (5000, 10_000, 64)
    short = SACConfig.for_steps(2000)
    assert (short.learning_starts, short.snapshot_every) == (1000, 100)

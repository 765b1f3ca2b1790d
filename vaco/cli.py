"""The `vaco` command line: typed dataclasses parsed by tyro, each a thin call into the library.

Every user error surfaces as a `VacoError`, printed as one line on stderr with exit status 2
and no traceback; tyro reports malformed flags itself, also with status 2.

``vaco train`` reads its flags from `vaco.loop.run.RunConfig` (its field docstrings are the help
texts), on top of a YAML file (``--config``) or, with ``--resume DIR``, the stored run.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Union

import tyro

from vaco.config import RunConfig
from vaco.errors import VacoError
from vaco.io import mean_std, read_config
from vaco.results import RunResult

Flag = Annotated[bool, tyro.conf.FlagCreatePairsOff]


def _print_table(result: RunResult) -> None:
    print(f"{result.algo} on {result.dataset} ({result.env_id})")
    print(f"{'seed':>6} {'final return':>14} {'final score':>12} {'best score':>11}")
    for seed, entry in result.per_seed.items():
        shown = [
            f"{s:.2f}" if s is not None else "None" for s in (entry.final.score, entry.best.score)
        ]
        print(f"{seed:>6} {entry.final.ret:>14.3f} {shown[0]:>12} {shown[1]:>11}")
    if result.score_mean is not None:
        print(
            f"normalised score: {mean_std(result.score_mean, result.score_std, 2)} "
            f"over {len(result.seeds)} seeds"
        )
    elif result.return_mean is not None:
        print(f"return: {mean_std(result.return_mean, result.return_std, 3)}")
    if result.success_mean is not None:
        what = "tasks completed" if result.success_metric == "tasks" else "success rate"
        print(f"{what}: {mean_std(result.success_mean, result.success_std, 3)}")


_ALGO_TYPES: dict[str, type] = {}


def algo_type(name: str) -> type:
    """A subclass of algorithm ``name``'s config that stands for that name (presets share a
    config class), documented by its summary: what its ``vaco train NAME`` subcommand parses."""
    from vaco.algos import spec_of

    if name not in _ALGO_TYPES:
        spec = spec_of(name)
        cls = dataclasses.make_dataclass(
            name.replace("-", "_").title().replace("_", ""),
            [],
            bases=(spec.config_cls,),
            frozen=True,
        )
        cls.__doc__ = f"{spec.summary} ({spec.config_cls.__name__})."
        cls.algo_name = name  # type: ignore[attr-defined]
        _ALGO_TYPES[name] = cls
    return _ALGO_TYPES[name]


def algo_choice(name: str, options: dict[str, Any] | None = None) -> Any:
    """Algorithm ``name``'s config as its subcommand's type, with ``options`` applied."""
    from vaco.algos import make_config

    config = make_config(name, options)
    return algo_type(name)(**{f.name: getattr(config, f.name) for f in dataclasses.fields(config)})


def algo_subcommands() -> Any:
    """One subcommand per algorithm name, each defaulting to that name's own config."""
    from vaco.algos import ALGORITHMS

    choices = [
        Annotated[
            algo_type(name),
            tyro.conf.subcommand(
                name, default=algo_choice(name), description=ALGORITHMS[name].summary
            ),
        ]
        for name in ALGORITHMS
    ]
    return Union[tuple(choices)]  # noqa: UP007


AlgoChoice = algo_subcommands()


def explicit_fields(args: Sequence[str], config_cls: type) -> set[str]:
    """The config fields named on the command line (``--meta-lr``, ``--no-meta-use-q``), so a
    value equal to the default is still the user's choice and no domain default replaces it."""
    flags = {a.split("=", 1)[0] for a in args if a.startswith("--")}
    out = set()
    for f in dataclasses.fields(config_cls):
        dash = f.name.replace("_", "-")
        if f"--{dash}" in flags or f"--no-{dash}" in flags:
            out.add(f.name)
    return out


@dataclass
class Train:
    """Train an algorithm on a dataset, several seeds at once: ``vaco train ALGO [flags]``,
    where ALGO's own fields (its typed config) are flags too; ``vaco train ALGO --help``
    lists them."""

    algo: AlgoChoice = field(default_factory=lambda: algo_choice("vaco"))  # type: ignore[valid-type]
    """The algorithm and its config (a subcommand)."""
    run: Annotated[RunConfig, tyro.conf.arg(name="")] = field(default_factory=RunConfig)
    config: str | None = None
    """YAML file of run settings: keys as the flags, algorithm fields under ``options:``."""
    out: str | None = None
    """Run directory (default runs/ALGO-DATASET)."""
    resume: str | None = None
    """Continue the run in this directory from its last checkpoint. The stored settings are
    kept; a flag that contradicts them is an error."""
    quiet: Flag = False
    """No progress bar."""
    args: Annotated[tuple[str, ...], tyro.conf.Suppress] = ()
    given: Annotated[dict[str, Any], tyro.conf.Suppress] = field(default_factory=dict)

    def run_config(self) -> RunConfig:
        """The run asked for: the chosen algorithm, and as options every field that differs
        from its default, that the YAML file or stored run set, or that a flag named."""
        from vaco.algos import overrides_of

        name: str = type(self.algo).algo_name  # type: ignore[attr-defined]
        named = explicit_fields(self.args, type(self.algo))
        given = self.given if self.run.algo == name else {}
        options = {
            **{k: getattr(self.algo, k) for k in {*given, *named}},
            **overrides_of(name, self.algo),
        }
        return RunConfig.from_dict({**self.run.to_dict(), "algo": name, "options": options})

    def main(self) -> int:
        from vaco.loop.train import train

        config = self.run_config()
        if self.resume:
            result = train(config, self.resume, resume=True, progress_bar=not self.quiet)
            _print_table(result)
            return 0
        out = self.out or f"runs/{config.algo}-{Path(config.dataset).stem.replace('/', '_')}"
        result = train(config, out, progress_bar=not self.quiet)
        _print_table(result)
        print(f"artifacts: {out}")
        return 0


@dataclass
class Eval:
    """Re-evaluate a saved run with its stored preprocessing."""

    dir: tyro.conf.Positional[str]
    """Run directory."""
    episodes: int | None = None
    """Episodes per seed (default: the run's eval_episodes)."""
    seed: int | None = None
    """Only this seed."""
    json: Flag = False
    """Print one JSON object, with each episode's return and length per seed
    (episode_returns, episode_lengths)."""

    def main(self) -> int:
        from vaco.loop.run import evaluate_run

        result = evaluate_run(self.dir, self.episodes, self.seed)
        if self.json:
            print(json.dumps(result.to_dict()))
        else:
            _print_table(result)
        return 0


@dataclass
class Compare:
    """Train several algorithms on one dataset and print a table (a stopped comparison
    continues where it stopped)."""

    algos: str = "bc,iql,vaco"
    """Comma-separated algorithms."""
    run: Annotated[RunConfig, tyro.conf.arg(name="")] = field(
        default_factory=lambda: RunConfig(eval_episodes=100, tensorboard=False)
    )
    """The settings every algorithm runs with (as `vaco train`'s)."""
    out: str = "runs/compare"
    """Directory for the runs, one per algorithm."""
    quiet: Flag = False
    """No progress bars."""

    def main(self) -> int:
        from vaco.sweep import compare

        base = self.run
        algos = [a for a in self.algos.split(",") if a]
        rows = compare(algos, base, self.out, not self.quiet, lambda m: print(m, flush=True))
        print()
        print(
            f"dataset {base.dataset}, seeds {','.join(map(str, base.seeds))}, {base.steps} "
            f"updates per phase, {base.eval_episodes} evaluation episodes per seed; score = "
            "mean ± std over seeds"
        )
        print(f"{'algorithm':<16} {'normalised score':>18} {'return':>18} {'updates/s/seed':>15}")
        for r in rows:
            score = "-" if r.score_mean is None else mean_std(r.score_mean, r.score_std, 2)
            ret = "-" if r.return_mean is None else mean_std(r.return_mean, r.return_std, 3)
            print(f"{r.algo:<16} {score:>18} {ret:>18} {r.updates_per_s_per_seed:>15.0f}")
        print(f"artifacts: {self.out}/<algorithm>/ (result.json, curves.png, metrics.jsonl)")
        return 0


@dataclass
class Sweep:
    """Run a grid of algorithms x datasets x seeds x overrides from a YAML config (see
    configs/): locally, one single-threaded process per core, or on Ray. Finished cells are
    skipped and killed ones resume, so a stopped sweep can be started again."""

    config: tyro.conf.Positional[str]
    """The sweep's YAML file."""
    out: str | None = None
    """Output directory (default: the config's out, else runs/sweeps/NAME)."""
    workers: int | None = None
    """Cells side by side on this machine (default: one per core)."""
    ray: str | None = None
    """Run the cells as Ray tasks: auto (an existing cluster), local (start one here) or an
    address."""
    retries: int = 2
    """How often a cell whose process died is started again (it resumes)."""
    gpus_per_cell: float = 0.0
    """With --ray: GPUs each cell asks for (fractions share a GPU)."""
    hours: float | None = None
    """The machine's time left (a batch job's limit): start only the cells expected to finish
    within this many hours, by the median time of the finished cells of the same algorithm
    label (and dataset); the rest wait for the next start."""
    dry_run: Flag = False
    """List the cells and exit."""
    quiet: Flag = False
    """No progress bar."""

    def main(self) -> int:
        from vaco.sweep import SweepConfig, run_sweep

        sweep = SweepConfig.load(self.config)
        if self.dry_run:
            for cell in sweep.cells():
                print(cell.key, cell.options)
            return 0
        report = run_sweep(
            sweep,
            self.out,
            self.workers,
            self.ray,
            not self.quiet,
            max_retries=self.retries,
            gpus_per_cell=self.gpus_per_cell,
            hours=self.hours,
        )
        print(f"{len(report['done'])} cells finished now; tables: vaco report {report['out']}")
        if report["left"]:
            print(
                f"{len(report['left'])} cells left for a later start (they would not finish in time)"
            )
        if report["failed"]:
            raise VacoError(f"{len(report['failed'])} cells failed: {', '.join(report['failed'])}")
        return 0


@dataclass
class Report:
    """Tables (markdown and CSV) and figures from the runs under a directory, with the
    paper's published numbers beside ours."""

    runs: tyro.conf.Positional[str]
    """A sweep's output directory, or any directory of vaco runs."""
    out: str | None = None
    """Where the report goes (default RUNS/report)."""
    no_studies: Flag = False
    """Skip the weight studies (Appendices F and G), which reload every VACO run."""
    columns: str | None = None
    """Only these labels, in this order (comma-separated): the table a paper would print,
    out of a grid with many variants."""
    add: tuple[str, ...] = ()
    """DIR:LABEL[,LABEL...]: borrow those columns from another run directory, such as
    a baseline another grid ran at the same protocol (several: `--add A:x B:y`)."""

    def main(self) -> int:
        from vaco.analysis.report import write_report

        columns = [c for c in (self.columns or "").split(",") if c]
        path = write_report(self.runs, self.out, not self.no_studies, columns, list(self.add))
        print(f"wrote {path}")
        return 0


@dataclass
class Info:
    """Summarise a dataset."""

    spec: tyro.conf.Positional[str]
    """An hdf5 path, a V-D4RL folder (main/TASK/TIER/84px or 64px), a Minari id, or a
    built-in name (projectile)."""
    json: Flag = False
    """Print one JSON object."""
    no_download: Flag = False
    """Never download Minari data."""
    check: Flag = False
    """Also run the sanity checks (next_observations continuity, distinct rows, actions
    predictable from observations)."""

    def main(self) -> int:
        from vaco.data import reference_scores
        from vaco.data.sources import load_any

        dataset = load_any(self.spec, download=not self.no_download)
        summary = dataset.summary()
        ref = reference_scores(dataset.info)
        if ref is not None:
            summary["ref_min_score"], summary["ref_max_score"] = ref
        if self.check:
            from vaco.data.checks import sanity_report

            summary.update({f"check_{k}": v for k, v in sanity_report(dataset).items()})
        if self.json:
            print(json.dumps(summary))
            return 0
        width = max(len(k) for k in summary)
        for key, value in summary.items():
            shown = f"{value:.4f}" if isinstance(value, float) else value
            print(f"{key:<{width}}  {shown}")
        return 0


@dataclass
class Score:
    """Rank a dataset's episodes by a VACO run's meta weights, beside its IQL critic's
    advantage; with known tiers, how well each separates them (AUROC, Pearson with return);
    how concentrated the weights are (beside IQL's exp(beta A)), and whether they order the
    rows inside each episode as the advantage does."""

    run: tyro.conf.Positional[str]
    """A VACO run directory."""
    dataset: str | None = None
    """The dataset to score (default: the one the run trained on)."""
    seed: int | None = None
    """Which of the run's seeds (default: the first)."""
    out: str | None = None
    """Where weights.npz and episodes.csv go (default RUN/scores)."""
    top: int = 5
    """Episodes shown at each end of the ranking."""

    def main(self) -> int:
        import numpy as np

        from vaco.analysis.scoring import score_run, write_scores

        result = score_run(self.run, self.dataset, self.seed)
        npz, table = write_scores(result, self.out or Path(self.run) / "scores")
        w, adv, ret = (
            result["episode_weight"],
            result["episode_advantage"],
            result["episode_return"],
        )
        tiers = result["episode_tier"]
        print(f"{result['dataset']}: {len(w)} episodes, seed {result['seed']} of {self.run}")
        print(f"{'':<28}{'meta weight':>14}{'IQL advantage':>16}")
        p = result["pearson_return"]
        print(f"{'Pearson with return':<28}{p['meta_weight']:>14.3f}{p['iql_advantage']:>16.3f}")
        e = result["effective_share"]
        print(f"{'effective share of rows':<28}{e['meta_weight']:>14.3f}{e['iql_weight']:>16.3f}")
        t = result["top_tenth_share"]
        print(f"{'weight on the top tenth':<28}{t['meta_weight']:>14.3f}{t['iql_weight']:>16.3f}")
        quantiles = ", ".join(f"{k} {v:.3g}" for k, v in result["weight_quantiles"].items())
        print(f"weight quantiles: {quantiles}")
        inside = result["pearson_advantage_within_episode"]
        print(
            "Pearson(weight, advantage) inside episodes: "
            + ("none (no episode has two rows)" if np.isnan(inside) else f"{inside:.3f}")
        )
        for pair, a in result["auroc"].items():
            print(f"{'AUROC ' + pair:<28}{a['meta_weight']:>14.3f}{a['iql_advantage']:>16.3f}")
        for tier, share in result.get("tier_shares", {}).items():
            print(f"{tier}: {share['weight']:.3f} of the weight on {share['rows']:.3f} of the rows")
        names = [k for k in result["by_step"][0] if k not in ("from", "to")]
        print("mean weight by steps into the episode: " + ", ".join(names))
        for b in result["by_step"]:
            span = f"{b['from']}-{b['to'] or ''}"
            cells = [
                "-"
                if b[t]["mean_weight"] is None
                else f"{b[t]['mean_weight']:.3f} ({b[t]['rows']})"
                for t in names
            ]
            print(f"  {span:>10}  " + "   ".join(cells))
        order = np.argsort(-w, kind="stable")
        n = min(self.top, len(order))
        for title, picks in (("best", order[:n]), ("worst", order[::-1][:n])):
            print(f"{title} episodes by meta weight:")
            for e in picks:
                tier = "" if tiers is None else f", {tiers[e]}"
                print(
                    f"  episode {e}: weight {w[e]:.4f}, return {ret[e]:.1f}, advantage {adv[e]:+.3f}{tier}"
                )
        print(f"wrote {npz} and {table}")
        return 0


@dataclass
class Filter:
    """Keep a dataset's best episodes by return and write them as a D4RL-layout hdf5 file: the
    data of 10% BC (``vaco train bc --dataset OUT``)."""

    spec: tyro.conf.Positional[str]
    """An hdf5 path, a Minari id or a built-in name (state observations)."""
    out: tyro.conf.Positional[str]
    """The hdf5 file to write."""
    best: float = 0.1
    """Fraction of the episodes to keep, those of highest undiscounted return."""
    no_download: Flag = False
    """Never download Minari data."""

    def main(self) -> int:
        from vaco.data import Dataset, write_hdf5
        from vaco.data.dataset import best_episodes
        from vaco.data.sources import load_any

        out = Path(self.out)
        if out.suffix not in (".hdf5", ".h5"):
            raise VacoError(f"{out}: the output must be an .hdf5 file; name it OUT.hdf5")
        dataset = load_any(self.spec, download=not self.no_download)
        if not isinstance(dataset, Dataset):
            raise VacoError(f"{self.spec}: only datasets of state observations can be filtered")
        kept = best_episodes(dataset, self.best)
        print_recorded(write_hdf5(kept, out), kept)
        return 0


@dataclass
class Record:
    """Record a D4RL-layout dataset in a Gymnasium environment."""

    env_id: tyro.conf.Positional[str]
    """Gymnasium id with a Box action space (Hopper-v5), or a zoo tier
    (hopper-medium-replay-v5) to rebuild offline from the shipped policies."""
    tiers: str = "random"
    """Comma-separated tiers (random, D4RL's SAC tiers, or a name for --policy)."""
    policy: str | None = None
    """A vaco-exported policy_seedN.npz to record."""
    size: int | None = None
    """Transitions per tier (default 100000; from the zoo, D4RL's sizes)."""
    seed: int = 0
    """Recording seed."""
    reference_episodes: int = 100
    """Episodes for the random reference score (0 skips)."""
    sac_steps: int = 1_000_000
    """SAC training steps for the behaviour policies (D4RL's 1M)."""
    sac_hidden: int = 256
    """SAC hidden units."""
    out: str = "datasets"
    """Output directory."""
    no_minari: Flag = False
    """Do not also store a Minari dataset."""
    resume: Flag = False
    """Continue the SAC run in OUT/behaviour."""
    pixels: int | None = None
    """Render ENV_ID, a DeepMind Control task (walker_walk), to frames of this many pixels and
    write V-D4RL's 84px layout to OUT/TASK/TIER/NNpx; tiers random, medium, expert and
    medium-expert, the last three from a SAC run on the task's states (--sac-steps, kept in
    OUT/behaviour/TASK, continued with --resume)."""

    def main(self) -> int:
        from vaco.data import write_hdf5
        from vaco.recording import zoo
        from vaco.recording.record import record_tier

        if self.size is not None and self.size < 1:
            raise VacoError(f"--size must be positive (got {self.size})")
        if self.pixels is not None:
            return self.record_pixels()
        out = Path(self.out)
        tiers = [t for t in self.tiers.split(",") if t]
        size = self.size or 100_000
        env_id = self.env_id
        zoo_name = zoo.parse_name(env_id)
        if zoo_name is not None:
            env_id, tier = zoo_name
            datasets = {tier: zoo.rebuild(env_id, tier, self.size, self.seed)}
        elif self.policy is not None or tiers == ["random"]:
            datasets = {
                t: record_tier(env_id, t, size, self.seed, self.policy, self.reference_episodes)
                for t in tiers
            }
        else:
            from vaco.recording.sac import SACConfig

            datasets = zoo.record_sac_tiers(
                env_id,
                tiers,
                size,
                self.seed,
                self.sac_steps,
                out,
                self.reference_episodes,
                SACConfig.for_steps(self.sac_steps, self.sac_hidden),
                resume=self.resume,
            )
        for tier, dataset in datasets.items():
            path = write_hdf5(dataset, out / f"{env_id.replace('/', '_')}-{tier}.hdf5")
            if not self.no_minari and importlib.util.find_spec("minari") is not None:
                from vaco.data.minari_io import minari_id, write_minari

                print(f"Minari dataset {write_minari(dataset, minari_id(env_id, tier))}")
            print_recorded(path, dataset)
        return 0

    def record_pixels(self) -> int:
        from vaco.data.vd4rl import read_vd4rl
        from vaco.recording.pixels import record_pixel_sac_tiers
        from vaco.recording.sac import SACConfig

        if self.policy is not None:
            raise VacoError(
                "--pixels records its own behaviour policies (SAC on the task's states); "
                "drop --policy"
            )
        size, pixels = self.size or 100_000, self.pixels or 84
        episodes = -(-size // 500)  # V-D4RL's episodes: 500 actions each; below 500, one cut
        cut = size if size < 500 else None
        folders = record_pixel_sac_tiers(
            self.env_id,
            [t for t in self.tiers.split(",") if t],
            self.out,
            episodes,
            pixels,
            self.seed,
            self.sac_steps,
            reference_episodes=self.reference_episodes,
            sac_config=SACConfig.for_steps(self.sac_steps, self.sac_hidden),
            resume=self.resume,
            max_steps=cut,
        )
        for folder in folders.values():
            print_recorded(folder, read_vd4rl(folder))
        return 0


def print_recorded(path: Path, dataset: Any) -> None:
    """What `vaco data record` prints of a tier it wrote: its size and mean return, its
    behaviours' returns and the sanity checks."""
    s = dataset.summary()
    print(
        f"{path}: {s['transitions']} transitions, {s['episodes']} episodes, return mean "
        f"{s['return_mean']:.2f}, ref_min {s['ref_min_score']}, ref_max {s['ref_max_score']}"
    )
    _print_behaviour(dataset)
    _print_check(dataset)


def _print_behaviour(dataset: Any) -> None:
    """The behaviour policies' average returns, sampled and deterministic, when known."""
    known = (dataset.info.extra or {}).get("behaviour_returns") or {}
    for name, returns in known.items():
        shown = ", ".join(f"{how} {value:.1f}" for how, value in returns.items())
        print(f"  behaviour {name}: average return {shown}")


def _print_check(dataset: Any) -> None:
    """The sanity checks of a dataset just recorded, and a warning if one fails."""
    from vaco.data.checks import sanity_report

    r = sanity_report(dataset)
    follows = (
        f"frames cohere {r['frame_coherence']:.4f}"
        if "frame_coherence" in r
        else f"next_observations continue {r['next_obs_continuity']:.4f}"
    )
    print(
        f"  checks: {follows}, distinct rows {r['distinct_obs_fraction']:.4f}, action R^2 from "
        f"a linear fit {r['action_r2_linear']:.3f}"
    )
    if not r["ok"]:
        print(
            "vaco: warning: this dataset fails a sanity check; see vaco.data.checks",
            file=sys.stderr,
        )


@dataclass
class ZooTrain:
    """Train SAC with snapshots and checkpoints (resumable), for a zoo entry."""

    env_id: tyro.conf.Positional[str]
    """Gymnasium id, e.g. Hopper-v5."""
    out: str
    """Training directory."""
    steps: int = 1_000_000
    """Environment steps."""
    seed: int = 0
    """Training seed."""
    resume: Flag = False
    """Continue from OUT/checkpoint.npz."""
    sac_hidden: int = 256
    """SAC hidden units."""

    def main(self) -> int:
        from vaco.recording.sac import SACConfig, train_sac

        if self.steps < 1:
            raise VacoError(f"--steps must be positive (got {self.steps})")
        config = SACConfig.for_steps(self.steps, self.sac_hidden)
        snapshots, _ = train_sac(
            self.env_id, self.steps, Path(self.out), self.seed, config, self.resume, print
        )
        print(
            f"{self.out}: {len(snapshots)} snapshots; last return {snapshots[-1].eval_return:.1f}"
        )
        return 0


@dataclass
class ZooBuild:
    """Pick medium and expert from a training run and write its zoo entry."""

    env_id: tyro.conf.Positional[str]
    """The run's Gymnasium id."""
    run: tyro.conf.Positional[str]
    """The training directory of vaco data zoo train."""
    upto: int | None = None
    """Use snapshots up to this step."""
    into: str | None = None
    """Zoo folder (default: vaco's own)."""

    def main(self) -> int:
        from vaco.recording import zoo

        into = Path(self.into) if self.into else zoo.ZOO_DIR
        path = zoo.build_entry(self.env_id, Path(self.run), into, self.upto)
        print(f"zoo entry written to {path}")
        return 0


@dataclass
class ZooList:
    """The shipped behaviour policies and their returns."""

    def main(self) -> int:
        from vaco.recording import zoo

        print(
            f"{'environment':<16}{'SAC steps':>10}{'random':>10}{'medium':>10}{'expert':>10}"
            f"{'D4RL max':>10}{'expert/max':>11}  commit"
        )
        for env_id, m in zoo.entries().items():
            ref = m["d4rl_ref_max_score"]
            ratio = f"{m['expert']['return'] / ref:.0%}" if ref else "-"
            print(
                f"{env_id:<16}{m['sac_steps']:>10}{m['random']['return']:>10.1f}"
                f"{m['medium']['return']:>10.1f}{m['expert']['return']:>10.1f}"
                f"{ref if ref is not None else '-':>10}{ratio:>11}  {m['commit'][:10]}"
            )
        return 0


def sub(cls: type, name: str, default: Any = None) -> Any:
    if default is None:
        return Annotated[cls, tyro.conf.subcommand(name)]
    return Annotated[cls, tyro.conf.subcommand(name, default=default)]


@dataclass
class Zoo:
    """The shipped behaviour policies (SAC snapshots)."""

    command: sub(ZooTrain, "train") | sub(ZooBuild, "build") | sub(ZooList, "list")  # type: ignore[valid-type]

    def main(self) -> int:
        return int(self.command.main())


@dataclass
class Data:
    """Inspect, record and filter datasets."""

    command: (
        sub(Info, "info")  # type: ignore[valid-type]
        | sub(Record, "record")  # type: ignore[valid-type]
        | sub(Filter, "filter")  # type: ignore[valid-type]
        | sub(Score, "score")  # type: ignore[valid-type]
        | sub(Zoo, "zoo")  # type: ignore[valid-type]
    )

    def main(self) -> int:
        return int(self.command.main())


def train_defaults(argv: Sequence[str]) -> Train:
    """What ``vaco train`` starts from before its flags: the stored run with ``--resume``, the
    YAML file with ``--config``, else `RunConfig`'s defaults."""
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--config")
    pre.add_argument("--resume")
    known, _ = pre.parse_known_args(list(argv))
    run = RunConfig()
    if known.resume:
        from vaco.loop.run import RunDir, stored_config

        run_dir = RunDir(Path(known.resume))
        if not run_dir.config.exists():
            raise VacoError(
                f"{known.resume}: no run to resume (config.yaml missing); start it with --out {known.resume}"
            )
        run = stored_config(run_dir)
    elif known.config:
        run = RunConfig.from_dict(read_config(known.config))
    algo = algo_choice(run.algo, run.options)
    return Train(algo=algo, run=run, args=tuple(argv), given=dict(run.options))


def command_type(train: Train) -> Any:
    return (
        sub(Train, "train", train)
        | sub(Eval, "eval")
        | sub(Compare, "compare")
        | sub(Sweep, "sweep")
        | sub(Report, "report")
        | sub(Data, "data")
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        train = train_defaults(args) if args[:1] == ["train"] else Train()
        command = tyro.cli(
            command_type(train),
            args=args,
            prog="vaco",
            description="Offline RL with VACO and baselines.",
            config=(
                tyro.conf.OmitSubcommandPrefixes,
                tyro.conf.OmitArgPrefixes,
                tyro.conf.CascadeSubcommandArgs,
            ),
        )
        return int(command.main())
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:  # tyro's own parse errors and --help
        return exc.code if isinstance(exc.code, int) else 2
    except KeyboardInterrupt:
        print("vaco: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

"""The `vaco` command line: a thin layer over the library.

Every user error surfaces as a `VacoError`, printed as one line on stderr with exit status 2
and no traceback.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections.abc import Sequence
from typing import Any


def _cmd_data_info(args: argparse.Namespace) -> int:
    from vaco.data import load_dataset, reference_scores

    dataset = load_dataset(args.spec, download=not args.no_download)
    summary = dataset.summary()
    ref = reference_scores(dataset.info)
    if ref is not None:
        summary["ref_min_score"], summary["ref_max_score"] = ref
    if args.check:
        from vaco.data.checks import sanity_report

        summary.update({f"check_{k}": v for k, v in sanity_report(dataset).items()})
    if args.json:
        print(json.dumps(summary))
        return 0
    width = max(len(k) for k in summary)
    for key, value in summary.items():
        shown = f"{value:.4f}" if isinstance(value, float) else value
        print(f"{key:<{width}}  {shown}")
    return 0


def _cmd_data_record(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vaco.data import write_hdf5, zoo
    from vaco.data.record import record_tier

    out = Path(args.out)
    tiers = [t for t in args.tiers.split(",") if t]
    size = args.size or 100_000
    env_id = args.env_id

    zoo_name = zoo.parse_name(env_id)
    if zoo_name is not None:
        env_id, tier = zoo_name
        datasets = {tier: zoo.rebuild(env_id, tier, args.size, args.seed)}
    elif args.policy is not None or tiers == ["random"]:
        datasets = {
            t: record_tier(env_id, t, size, args.seed, args.policy, args.reference_episodes)
            for t in tiers
        }
    else:
        from vaco.behaviour.sac import SACConfig

        config = SACConfig(
            hidden=args.sac_hidden,
            learning_starts=min(5000, args.sac_steps // 2),
            snapshot_every=max(1, args.sac_steps // 20),
        )
        datasets = zoo.record_sac_tiers(
            env_id,
            tiers,
            size,
            args.seed,
            args.sac_steps,
            out,
            args.reference_episodes,
            config,
            resume=args.resume,
        )
    for tier, dataset in datasets.items():
        path = write_hdf5(dataset, out / f"{env_id.replace('/', '_')}-{tier}.hdf5")
        if not args.no_minari and importlib.util.find_spec("minari") is not None:
            from vaco.data.minari_io import minari_id, write_minari

            print(f"Minari dataset {write_minari(dataset, minari_id(env_id, tier))}")
        s = dataset.summary()
        print(
            f"{path}: {s['transitions']} transitions, {s['episodes']} episodes, "
            f"return mean {s['return_mean']:.2f}, ref_min {s['ref_min_score']}, ref_max {s['ref_max_score']}"
        )
        _print_check(dataset)
    return 0


def _print_check(dataset: Any) -> None:
    """The sanity checks of a dataset just recorded, and a warning if one fails."""
    from vaco.data.checks import sanity_report

    r = sanity_report(dataset)
    print(
        f"  checks: next_observations continue {r['next_obs_continuity']:.4f}, distinct rows "
        f"{r['distinct_obs_fraction']:.4f}, action R^2 from a linear fit {r['action_r2_linear']:.3f}"
    )
    if not r["ok"]:
        print(
            "vaco: warning: this dataset fails a sanity check; see vaco.data.checks",
            file=sys.stderr,
        )


def _cmd_zoo_train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vaco.behaviour.sac import SACConfig, train_sac

    config = SACConfig(hidden=args.sac_hidden)
    snapshots, _ = train_sac(
        args.env_id, args.steps, Path(args.out), args.seed, config, args.resume, print
    )
    print(f"{args.out}: {len(snapshots)} snapshots; last return {snapshots[-1].eval_return:.1f}")
    return 0


def _cmd_zoo_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vaco.data import zoo

    into = Path(args.into) if args.into else zoo.ZOO_DIR
    path = zoo.build_entry(args.env_id, Path(args.run), into, args.upto)
    print(f"zoo entry written to {path}")
    return 0


def _cmd_zoo_list(args: argparse.Namespace) -> int:
    from vaco.data import zoo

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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vaco", description="Offline RL with VACO and baselines.")
    commands = parser.add_subparsers(dest="command", required=True)

    data = commands.add_parser("data", help="inspect and record datasets")
    data_cmds = data.add_subparsers(dest="data_command", required=True)
    info = data_cmds.add_parser("info", help="summarise a dataset")
    info.add_argument("spec", help="an hdf5 path, a Minari id, or a built-in name (projectile)")
    info.add_argument("--json", action="store_true", help="print one JSON object")
    info.add_argument("--no-download", action="store_true", help="never download Minari data")
    info.add_argument(
        "--check",
        action="store_true",
        help="also run the sanity checks (next_observations continuity, distinct rows, "
        "actions predictable from observations)",
    )
    info.set_defaults(func=_cmd_data_info)
    record = data_cmds.add_parser(
        "record", help="record a D4RL-layout dataset in a Gymnasium environment"
    )
    record.add_argument(
        "env_id",
        help="Gymnasium id with a Box action space (Hopper-v5), or a zoo tier "
        "(hopper-medium-replay-v5) to rebuild offline from the shipped policies",
    )
    record.add_argument(
        "--tiers", default="random", help="comma-separated tiers (random, or a name for --policy)"
    )
    record.add_argument("--policy", default=None, help="a vaco-exported policy_seedN.npz to record")
    record.add_argument(
        "--size",
        type=int,
        default=None,
        help="transitions per tier (default 100000; from the zoo, D4RL's sizes)",
    )
    record.add_argument("--seed", type=int, default=0, help="recording seed")
    record.add_argument(
        "--reference-episodes",
        dest="reference_episodes",
        type=int,
        default=100,
        help="episodes for the random reference score (default 100; 0 skips)",
    )
    record.add_argument(
        "--sac-steps",
        dest="sac_steps",
        type=int,
        default=1_000_000,
        help="SAC training steps for the behaviour policies (default 1M, as D4RL)",
    )
    record.add_argument(
        "--sac-hidden", dest="sac_hidden", type=int, default=256, help="SAC hidden units"
    )
    record.add_argument("--out", default="datasets", help="output directory (default datasets/)")
    record.add_argument(
        "--no-minari", action="store_true", help="do not also store a Minari dataset"
    )
    record.add_argument(
        "--resume", action="store_true", help="continue the SAC run in OUT/behaviour"
    )
    record.set_defaults(func=_cmd_data_record)

    zoo = data_cmds.add_parser("zoo", help="the shipped behaviour policies (SAC snapshots)")
    zoo_cmds = zoo.add_subparsers(dest="zoo_command", required=True)
    zoo_train = zoo_cmds.add_parser(
        "train", help="train SAC with snapshots and checkpoints (resumable), for a zoo entry"
    )
    zoo_train.add_argument("env_id", help="Gymnasium id, e.g. Hopper-v5")
    zoo_train.add_argument("--steps", type=int, default=1_000_000, help="environment steps")
    zoo_train.add_argument("--seed", type=int, default=0, help="training seed")
    zoo_train.add_argument("--out", required=True, help="training directory")
    zoo_train.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.npz")
    zoo_train.add_argument(
        "--sac-hidden", dest="sac_hidden", type=int, default=256, help="SAC hidden units"
    )
    zoo_train.set_defaults(func=_cmd_zoo_train)
    zoo_build = zoo_cmds.add_parser(
        "build", help="pick medium and expert from a training run and write its zoo entry"
    )
    zoo_build.add_argument("env_id", help="the run's Gymnasium id")
    zoo_build.add_argument("run", help="the training directory of vaco data zoo train")
    zoo_build.add_argument("--upto", type=int, default=None, help="use snapshots up to this step")
    zoo_build.add_argument("--into", default=None, help="zoo folder (default: vaco's own)")
    zoo_build.set_defaults(func=_cmd_zoo_build)
    zoo_list = zoo_cmds.add_parser("list", help="the shipped behaviour policies and their returns")
    zoo_list.set_defaults(func=_cmd_zoo_list)

    from vaco import runner_cli

    runner_cli.add_commands(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from vaco.errors import VacoError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except VacoError as exc:
        print(f"vaco: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vaco: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

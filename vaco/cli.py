"""The `vaco` command line: a thin layer over the library.

Every user error surfaces as a `VacoError`, printed as one line on stderr with exit status 2
and no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence


def _cmd_data_info(args: argparse.Namespace) -> int:
    from vaco.data import load_dataset, reference_scores

    dataset = load_dataset(args.spec, download=not args.no_download)
    summary = dataset.summary()
    ref = reference_scores(dataset.info)
    summary["ref_min_score"], summary["ref_max_score"] = ref if ref else (None, None)
    if args.json:
        print(json.dumps(summary))
        return 0
    width = max(len(k) for k in summary)
    for key, value in summary.items():
        shown = f"{value:.4f}" if isinstance(value, float) else value
        print(f"{key:<{width}}  {shown}")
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
    info.set_defaults(func=_cmd_data_info)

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

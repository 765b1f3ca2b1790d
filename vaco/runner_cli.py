"""`vaco train` and `vaco eval`: argument parsing over `vaco.train`."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import yaml

from vaco.errors import VacoError

RUN_FLAGS = (
    "algo",
    "dataset",
    "seeds",
    "steps",
    "chunk",
    "eval_every",
    "eval_episodes",
    "env",
    "ref_min",
    "ref_max",
    "parallel",
)


def _seeds(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"seeds must be integers separated by commas, got {text!r}"
        ) from exc


def _set(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set takes FIELD=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    return key.strip(), value.strip()


def _load_yaml(path: str) -> dict[str, Any]:
    p = Path(path)
    if not p.exists():
        raise VacoError(f"{path}: no such config file")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise VacoError(
            f"{path}: not valid YAML ({exc.__class__.__name__}); fix the syntax"
        ) from exc
    if not isinstance(data, dict):
        raise VacoError(f"{path}: expected a mapping of settings at the top level")
    return data


def _print_table(result: dict[str, Any]) -> None:
    print(f"{result['algo']} on {result['dataset']} ({result.get('env_id')})")
    print(f"{'seed':>6} {'final return':>14} {'final score':>12} {'best score':>11}")
    for seed, entry in result.get("per_seed", {}).items():
        fs = entry["final"].get("score")
        bs = entry["best"].get("score")
        print(
            f"{seed:>6} {entry['final']['return']:>14.3f} {fs if fs is None else f'{fs:.2f}':>12} {bs if bs is None else f'{bs:.2f}':>11}"
        )
    if "score_mean" in result:
        print(
            f"normalised score: {result['score_mean']:.2f} ± {result['score_std']:.2f} over {len(result['seeds'])} seeds"
        )
    elif "return_mean" in result:
        print(f"return: {result['return_mean']:.3f} ± {result['return_std']:.3f}")


def cmd_train(args: argparse.Namespace) -> int:
    from vaco.algos import ALGORITHMS
    from vaco.algos.base import config_fields
    from vaco.train import RunConfig, train

    if args.list_options:
        algo = args.algo or "vaco"
        if algo not in ALGORITHMS:
            raise VacoError(f"unknown algorithm '{algo}'; choose one of {', '.join(ALGORITHMS)}")
        spec = ALGORITHMS[algo]
        print(f"{algo}: {spec.summary}  (set with --set FIELD=VALUE)")
        for name, type_name, default, help_text in config_fields(spec.config_cls):
            shown = spec.preset.get(name, default)
            print(f"  {name} ({type_name}, default {shown}): {help_text}")
        return 0
    if args.resume:
        result = train(RunConfig(), args.resume, resume=True, progress_bar=not args.quiet)
        _print_table(result)
        return 0
    settings: dict[str, Any] = _load_yaml(args.config) if args.config else {}
    options = dict(settings.pop("options", {}) or {})
    for flag in RUN_FLAGS:
        value = getattr(args, flag)
        if value is not None:
            settings[flag] = value
    options.update(dict(args.set or []))
    settings["options"] = options
    if args.no_tensorboard:
        settings["tensorboard"] = False
    run = RunConfig.from_dict(settings)
    out = args.out or f"runs/{run.algo}-{Path(run.dataset).stem.replace('/', '_')}"
    result = train(run, out, progress_bar=not args.quiet)
    _print_table(result)
    print(f"artifacts: {out}")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    from vaco.checkpoint import load_checkpoint
    from vaco.train import CHECKPOINT, Run, RunConfig, summarize

    out = Path(args.dir)
    config_path = out / "config.yaml"
    if not config_path.exists():
        raise VacoError(f"{out}: not a vaco run directory (config.yaml missing)")
    stored = yaml.safe_load(config_path.read_text(encoding="utf-8"))
    run_cfg = RunConfig.from_dict(stored["run"])
    run = Run(run_cfg)
    carry, _ = load_checkpoint(out / CHECKPOINT, run.initial_carry())
    state = carry["state"]
    seeds = run.seeds
    if args.seed is not None:
        if args.seed not in seeds:
            raise VacoError(f"seed {args.seed} is not in this run (seeds {seeds})")
        i = seeds.index(args.seed)
        import jax

        state = jax.tree_util.tree_map(lambda x: x[i : i + 1], state)
        seeds = [args.seed]
        run.seeds = seeds
    episodes = args.episodes or run_cfg.eval_episodes
    returns = run.evaluate(state, episodes, seeds)
    if returns is None:
        raise VacoError("no evaluation environment; pass --env when training")
    summary = summarize(run, [{"step": -1, "returns": returns.tolist()}])
    result = {
        "algo": run_cfg.algo,
        "dataset": run.dataset.info.name,
        "env_id": run.env_id,
        "seeds": seeds,
        **summary,
    }
    if args.json:
        print(json.dumps(result))
    else:
        _print_table(result)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """Train several algorithms on one dataset with the same seeds; print them side by side."""
    from vaco.train import RunConfig, train

    algos = [a for a in args.algos.split(",") if a]
    out = Path(args.out)
    rows = []
    for algo in algos:
        run = RunConfig(
            algo=algo,
            dataset=args.dataset,
            seeds=args.seeds,
            steps=args.steps,
            eval_episodes=args.eval_episodes,
            tensorboard=False,
        )
        run_dir = out / algo
        resume = (run_dir / "config.yaml").exists() and not (run_dir / "result.json").exists()
        if (run_dir / "result.json").exists():
            result = json.loads((run_dir / "result.json").read_text(encoding="utf-8"))
        else:
            print(f"training {algo} ({len(run.seeds)} seeds)...", flush=True)
            result = train(run, run_dir, resume=resume, progress_bar=not args.quiet)
        rows.append(result)
    print()
    print(
        f"dataset {args.dataset}, seeds {','.join(map(str, args.seeds))}, {args.steps} updates per phase, "
        f"{args.eval_episodes} evaluation episodes per seed; score = mean ± std over seeds"
    )
    print(f"{'algorithm':<16} {'normalised score':>18} {'return':>18} {'updates/s/seed':>15}")
    for r in rows:
        score = f"{r['score_mean']:.2f} ± {r['score_std']:.2f}" if "score_mean" in r else "-"
        ret = f"{r['return_mean']:.3f} ± {r['return_std']:.3f}" if "return_mean" in r else "-"
        print(f"{r['algo']:<16} {score:>18} {ret:>18} {r['updates_per_s_per_seed']:>15.0f}")
    print(f"artifacts: {out}/<algorithm>/ (result.json, curves.png, metrics.jsonl)")
    return 0


def add_commands(commands: Any) -> None:
    cmp = commands.add_parser(
        "compare", help="train several algorithms on one dataset and print a table"
    )
    cmp.add_argument(
        "--algos", default="bc,iql,vaco", help="comma-separated algorithms (default bc,iql,vaco)"
    )
    cmp.add_argument("--dataset", default="projectile", help="dataset SPEC (default projectile)")
    cmp.add_argument(
        "--seeds", type=_seeds, default=(0, 1, 2), help="comma-separated seeds (default 0,1,2)"
    )
    cmp.add_argument("--steps", type=int, default=5000, help="updates per phase (default 5000)")
    cmp.add_argument(
        "--eval-episodes",
        dest="eval_episodes",
        type=int,
        default=100,
        help="episodes per seed (default 100)",
    )
    cmp.add_argument(
        "--out", default="runs/compare", help="directory for the runs (default runs/compare)"
    )
    cmp.add_argument("--quiet", action="store_true", help="no progress bars")
    cmp.set_defaults(func=cmd_compare)

    train = commands.add_parser(
        "train", help="train an algorithm on a dataset, several seeds at once"
    )
    train.add_argument(
        "--algo",
        default=None,
        help="algorithm name (vaco, iql, bc, td3bc, td3, bc-awr, bc-value, vaco-alg2, vaco-no-q, vaco-no-state, vaco-no-noise)",
    )
    train.add_argument(
        "--dataset", default=None, help="hdf5 path, Minari id or built-in name (default projectile)"
    )
    train.add_argument(
        "--seeds", type=_seeds, default=None, help="comma-separated seeds (default 0,1,2)"
    )
    train.add_argument("--steps", type=int, default=None, help="updates per phase (default 5000)")
    train.add_argument(
        "--chunk", type=int, default=None, help="updates per compiled call (default 500)"
    )
    train.add_argument(
        "--eval-every",
        dest="eval_every",
        type=int,
        default=None,
        help="evaluate every N updates (default: end of each policy phase)",
    )
    train.add_argument(
        "--eval-episodes",
        dest="eval_episodes",
        type=int,
        default=None,
        help="episodes per seed and evaluation (default 10)",
    )
    train.add_argument("--env", default=None, help="evaluation env id (default: from the dataset)")
    train.add_argument(
        "--ref-min", dest="ref_min", type=float, default=None, help="reference min score"
    )
    train.add_argument(
        "--ref-max", dest="ref_max", type=float, default=None, help="reference max score"
    )
    train.add_argument(
        "--parallel",
        default=None,
        choices=["auto", "vmap", "processes"],
        help="seeds under vmap in one program, or one process per core (default auto: the faster here)",
    )
    train.add_argument(
        "--set",
        action="append",
        type=_set,
        metavar="FIELD=VALUE",
        help="override an algorithm config field",
    )
    train.add_argument(
        "--config",
        default=None,
        help="YAML file with the same settings (keys as the flags, options: {...})",
    )
    train.add_argument("--out", default=None, help="run directory (default runs/ALGO-DATASET)")
    train.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="continue a killed run from its last checkpoint",
    )
    train.add_argument(
        "--list-options", action="store_true", help="list the algorithm's config fields"
    )
    train.add_argument("--no-tensorboard", action="store_true", help="skip TensorBoard event files")
    train.add_argument("--quiet", action="store_true", help="no progress bar")
    train.set_defaults(func=cmd_train)

    ev = commands.add_parser("eval", help="re-evaluate a saved run")
    ev.add_argument("dir", help="run directory")
    ev.add_argument("--episodes", type=int, default=None, help="episodes per seed")
    ev.add_argument("--seed", type=int, default=None, help="only this seed")
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    ev.set_defaults(func=cmd_eval)

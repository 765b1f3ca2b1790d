"""Render every results file in benchmarks/results/ into benchmarks/results/RESULTS.md.

Tables come from the JSON files the benchmarks wrote, never typed by hand:

    python -m benchmarks.report
"""

from __future__ import annotations

import json
from pathlib import Path

from vaco.io import mean_std, write_text

RESULTS = Path(__file__).resolve().parent / "results"


def projectile_section() -> list[str]:
    lines = [
        "## Projectile toy (benchmarks/projectile.py)",
        "",
        "Mean distance as a fraction of the analytic optimum at 100 evenly spaced heights, and mean "
        "absolute angle error, mean ± std over seeds (ddof 0). `corr(w, A)`: Pearson correlation of "
        "VACO's learned weights with the critic's advantage Q - V over the dataset, per seed.",
        "",
        "| file | commit | dataset | steps/phase | algorithm | options | fraction of optimum | angle error (deg) | corr(w, A) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for path in sorted(RESULTS.glob("projectile-*.json")):
        report = json.loads(path.read_text())
        for row in report["rows"]:
            corr = ", ".join(f"{c:+.2f}" for c in row.get("pearson_weight_advantage", [])) or "-"
            opts = ", ".join(f"{k}={v}" for k, v in row["options"].items()) or "defaults"
            lines.append(
                f"| {path.stem} | {report['commit'][:8]} | {report.get('dataset', 'projectile')} | {report['steps_per_phase']} | {row['algo']} | {opts} | "
                f"{mean_std(row['fraction_mean'], row['fraction_std'], 4)} | {mean_std(row['angle_error_mean'], row['angle_error_std'], 2)} | {corr} |"
            )
    return lines + [""]


def meta_weight_section() -> list[str]:
    lines = [
        "## Meta weights on projectile-medium-expert (benchmarks/meta_weights.py)",
        "",
        "| file | commit | seed | weight share on expert | mean weight expert / medium | Pearson(w, quality) | Spearman(w, quality) | Pearson(w, return) | Pearson(w, Q) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for path in sorted(RESULTS.glob("meta-weights-*.json")):
        report = json.loads(path.read_text())
        for r in report["rows"]:
            lines.append(
                f"| {path.stem} | {report['commit'][:8]} | {r['seed']} | {r.get('weight_share_expert', float('nan')):.3f} | "
                f"{r['weight_mean_expert']:.3f} / {r['weight_mean_medium']:.3f} | {r.get('pearson_weight_quality', float('nan')):+.3f} | "
                f"{r.get('spearman_weight_quality', float('nan')):+.3f} | {r['pearson_episode_weight_return']:+.3f} | {r['pearson_weight_q']:+.3f} |"
            )
    return lines + [""]


def throughput_section() -> list[str]:
    lines = []
    for path in sorted(RESULTS.glob("throughput-*.json")):
        r = json.loads(path.read_text())
        lines += [
            f"## Throughput: {path.stem} (benchmarks/throughput.py)",
            "",
            f"commit {r['commit'][:8]}, machine {r['machine']}, backend {r['backend']}, "
            f"float32 matmul ceiling {r['matmul_ceiling_gflops']:.1f} GFLOP/s in XLA"
            + (
                f", {r['numpy_blas_ceiling_gflops']:.1f} in NumPy's BLAS"
                if "numpy_blas_ceiling_gflops" in r
                else ""
            )
            + f", chunk {r['chunk']}, median of {r['reps']}.",
            "",
        ]
        if "ceilings_gflops" in r:
            lines += [
                "float32 matmul ceilings (GFLOP/s), measured in the same passes: "
                + ", ".join(f"{k} {v:.1f}" for k, v in r["ceilings_gflops"].items())
                + " (256^3 is the updates' own shape: batch 256 by 256 hidden units).",
                "",
            ]
        lines += [
            "| case | seeds | updates/s per seed | updates/s total | MFLOP/update | GFLOP/s | % of XLA ceiling | % of BLAS ceiling | % of XLA at 256^3 |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for row in r["rows"]:
            blas = row.get("fraction_of_blas_ceiling")
            shape = row.get("fraction_of_shape_ceiling")
            lines.append(
                f"| {row['case']} | {row['seeds']} | {row['updates_per_s_per_seed']:.1f} | {row['updates_per_s_total']:.1f} | "
                f"{row['flops_per_update'] / 1e6:.1f} | {row['gflops_achieved']:.1f} | {100 * row['fraction_of_ceiling']:.0f}% | "
                + " | ".join("-" if x is None else f"{100 * x:.0f}%" for x in (blas, shape))
                + " |"
            )
        for case, got in (r.get("op_time_shares") or {}).items():
            if got:
                top = ", ".join(f"{k} {v:.2f}" for k, v in got["top_ops_ms_per_update"].items())
                lines.append(
                    f"\n{case}, profiled: {got['op_ms_per_update']:.2f} ms of XLA thunks per update "
                    f"(both threads; {got['wall_ms_per_update_traced']:.2f} ms wall while traced), "
                    f"{100 * got['matmul_share']:.0f}% of it in matmul kernels. Largest (ms): {top}."
                )
        for p in r.get("parallel_modes", []):
            lines.append(
                f"\n2 seeds of {p['algo']}: vmap in one process {p['vmap_2_seeds_total']:.1f} updates/s, "
                f"two single-threaded processes {p['processes_2x1_total']:.1f} updates/s ({p['processes_over_vmap']:.2f}x)."
            )
        ev = r["eval"]
        env_part = (
            f" ({ev['env_seconds']:.2f} s stepping the environments alone)"
            if "env_seconds" in ev
            else ""
        )
        spread = (
            f", median of {len(ev['samples_seconds'])} (slowest {max(ev['samples_seconds']):.2f} s)"
            if "samples_seconds" in ev
            else ""
        )
        lines += [
            f"\nEvaluation: {ev['episodes']:.0f} Hopper-v5 episodes x {ev['steps_per_episode']:.0f} steps in {ev['seconds']:.2f} s{env_part}{spread}.",
            "",
        ]
        lines += _scaling_lines(r.get("scaling")) + _peer_lines(r.get("peers"))
    return lines


def _scaling_lines(scaling: dict | None) -> list[str]:
    if not scaling:
        return []
    lines = [
        "Scaling with seeds under vmap (updates/s in total):",
        "",
        "| case | seeds | total | per seed |",
        "| --- | --- | --- | --- |",
    ]
    lines += [
        f"| {x['case']} | {x['seeds']} | {x['updates_per_s_total']:.1f} | {x['updates_per_s_per_seed']:.1f} |"
        for x in scaling["seeds"]
    ]
    lines += [
        "",
        "Scaling with the dataset's size (IQL, 1 seed):",
        "",
        "| transitions | updates/s |",
        "| --- | --- |",
    ]
    lines += [
        f"| {x['transitions']} | {x['updates_per_s_per_seed']:.1f} |" for x in scaling["data"]
    ]
    for m in scaling.get("memory", []):
        lines.append(
            f"\nPeak memory of one process with {m['transitions']} transitions and {m['seeds']} {m['algo']} seeds: "
            f"{m['peak_rss_mb']:.0f} MB resident (the arrays: {m['dataset_mb']:.0f} MB)."
        )
    return lines + [""]


def _peer_lines(peers: dict | None) -> list[str]:
    if not peers or not peers.get("reference"):
        return []
    ref = peers["reference"]
    lines = [
        f"Against {ref['case']} (benchmarks/peers.py, torch {ref['torch']}, {ref['threads']} threads), "
        f"timed in this run: {ref['updates_per_s']:.1f} updates/s.",
        "",
        "| vaco update (1 seed) | updates/s | ratio | issue's target | GFLOP/s achieved | GFLOP/s the target needs | needed, as a share of each ceiling |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for case, x in peers["ratios"].items():
        need = x.get("needed_fraction_of")
        lines.append(
            f"| {case} | {x['updates_per_s']:.1f} | {x['ratio']:.2f}x | {x['target_ratio']:.2f}x | "
            + (
                f"{x['gflops_achieved']:.1f} | {x['gflops_needed']:.1f} | "
                + ", ".join(f"{100 * v:.0f}% of {k}" for k, v in need.items())
                if need
                else "- | - | -"
            )
            + " |"
        )
    return lines + [""]


def levers_section() -> list[str]:
    lines = []
    for path in sorted(RESULTS.glob("levers-*.json")):
        r = json.loads(path.read_text())
        lines += [
            f"## Speed levers: {path.stem} (benchmarks/levers.py)",
            "",
            f"commit {r['commit'][:8]}, machine {r['machine']}; one twin-critic step (forward, backward, Adam) "
            f"at batch {r['sizes']['batch']}, medians over interleaved passes.",
            "",
            "| twin critics | steps/s | against separate f32 |",
            "| --- | --- | --- |",
        ]
        for name, value in r["twin_critic_steps_per_s"].items():
            lines.append(f"| {name} | {value:.1f} | {r['ratios_to_separate_f32'][name]:.2f}x |")
        mm = r["matmul_chain_gflops"]
        lines += [
            f"\nXLA matmul chain: float32 {mm['float32']:.0f}, bfloat16 {mm['bfloat16']:.0f} GFLOP/s.",
            "",
        ]
    return lines


def physics_section() -> list[str]:
    lines = []
    for path in sorted(RESULTS.glob("physics-*.json")):
        r = json.loads(path.read_text())
        base = r["seconds"]["gymnasium"]
        lines += [
            f"## Batched physics for evaluation: {path.stem} (benchmarks/physics.py)",
            "",
            f"commit {r['commit'][:8]}, machine {r['machine']}; {r['envs']} {r['env']} environments, "
            f"{r['steps']} steps of the same random actions, medians of {r['passes']} interleaved passes.",
            "",
            "| stepping | seconds | of Gymnasium's |",
            "| --- | --- | --- |",
        ]
        lines += [f"| {k} | {v:.3f} | {v / base:.2f}x |" for k, v in r["seconds"].items()]
        drift = ", ".join(f"{v:.1e} after {k}" for k, v in r["max_state_drift_after_step"].items())
        lines += [
            f"\nLargest deviation of the rollout's (qpos, qvel) from stepping the same MjData in turn: {drift}.",
            "",
        ]
    return lines


def domains_section() -> list[str]:
    lines = []
    for path in sorted(RESULTS.glob("domains-*.json")):
        r = json.loads(path.read_text())
        lines += [
            f"## AntMaze, Adroit and Kitchen: {path.stem} (benchmarks/domains.py)",
            "",
            f"commit {r['commit'][:8]}, machine {r['machine']}, 1 seed, batch 256, medians of {r['reps']} interleaved passes.",
            "",
            "| task | update | obs | act | updates/s | of Hopper's |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for x in r["updates"]:
            lines.append(
                f"| {x['task']} | {x['update']} | {x['obs']} | {x['act']} | {x['updates_per_s']:.1f} | {x['ratio_to_hopper']:.2f}x |"
            )
        lines += [
            "",
            "| task | env | episodes | env steps | seconds | in the envs | env steps/s | seconds, envs reused |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for e in r["evaluation"]:
            reused = e.get("seconds_reusing_envs")
            lines.append(
                f"| {e['task']} | {e['env_id']} | {e['episodes']} | {e['env_steps']} | {e['seconds']:.2f} | "
                f"{e['env_seconds']:.2f} | {e['env_steps_per_s']:.0f} | "
                + ("-" if reused is None else f"{reused:.2f}")
                + " |"
            )
        lines.append("")
    return lines


def behaviour_section() -> list[str]:
    lines = []
    for path in sorted(RESULTS.glob("behaviour-*.json")):
        r = json.loads(path.read_text())
        lines += [
            f"## Behaviour policies: {path.stem} (benchmarks/behaviour.py)",
            "",
            f"commit {r['commit'][:8]}, machine {r['machine']}, SAC on {r['env']}, environment steps/s.",
            "",
            "| SAC | runs | median |",
            "| --- | --- | --- |",
        ]
        for name, runs in r["sac_steps_per_s"].items():
            median = r["sac_steps_per_s_median"][name]
            lines.append(f"| {name} | {', '.join(f'{x:.0f}' for x in runs)} | {median:.0f} |")
        for tier, b in r["rebuild"].items():
            lines.append(
                f"\nRebuilt {r['env']} {tier} from the zoo: {b['transitions']} transitions in {b['seconds']:.0f} s."
            )
        lines.append("")
    return lines


def main() -> None:
    lines = [
        "# Benchmark results",
        "",
        "Generated by `python -m benchmarks.report` from the JSON files beside it.",
        "",
    ]
    lines += projectile_section() + meta_weight_section() + throughput_section()
    lines += behaviour_section() + levers_section() + physics_section() + domains_section()
    write_text(RESULTS / "RESULTS.md", "\n".join(lines) + "\n")
    print(f"wrote {RESULTS / 'RESULTS.md'}")


if __name__ == "__main__":
    main()

"""Which hypergradient is faster here: autodiff or closed form, over interleaved passes.

One bi-level update at Hopper sizes (`benchmarks.throughput.time_case`, one seed, one
process), timed for each form in turn, ``--passes`` times, so that the machine's drift hits
both alike. Reports each pass's updates/s, the medians, and in how many passes each form won.

    python -m benchmarks.hypergradient --passes 5   # writes benchmarks/results/hypergradient-<machine>.json
"""

from __future__ import annotations

import argparse

import numpy as np

from benchmarks.common import write_result
from benchmarks.throughput import time_case
from vaco.provenance import machine_id

FORMS = ("autodiff", "closed-form")


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--passes", type=int, default=5)
    parser.add_argument("--reps", type=int, default=3, help="timed chunks per case (median)")
    parser.add_argument("--seeds", type=int, default=1)
    args = parser.parse_args(argv)
    rates: dict[str, list[float]] = {f: [] for f in FORMS}
    for i in range(args.passes):
        order = FORMS if i % 2 == 0 else FORMS[::-1]
        for form in order:
            row = time_case("vaco", {"hypergradient": form}, 1, args.seeds, args.reps)
            rates[form].append(row["updates_per_s_per_seed"])
        print(
            f"pass {i + 1}: " + ", ".join(f"{f} {rates[f][-1]:.1f} upd/s" for f in FORMS),
            flush=True,
        )
    wins = {
        f: int(sum(rates[f][i] > rates[g][i] for i in range(args.passes)))
        for f, g in (FORMS, FORMS[::-1])
    }
    medians = {f: float(np.median(rates[f])) for f in FORMS}
    print(f"medians: {medians}; passes won: {wins}")
    report: dict[str, object] = {
        "seeds": args.seeds,
        "passes": args.passes,
        "updates_per_s_per_seed": rates,
        "medians": medians,
        "passes_won": wins,
        "closed_form_over_autodiff": medians["closed-form"] / medians["autodiff"],
    }
    write_result(f"hypergradient-{machine_id()}", report)
    return report


if __name__ == "__main__":
    main()

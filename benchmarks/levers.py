"""Speed levers measured before building them: stacked twin critics and bfloat16 matmuls.

At Hopper sizes (batch 256, input 11 + 3, two hidden layers of 256), one twin-critic step
(forward, backward and Adam, inside a compiled `lax.scan` of `--inner` steps):

- ``separate f32``: two critics as two parameter trees, applied one after the other (vaco's
  current twin critic);
- ``stacked f32``: one parameter tree with a leading axis of 2, applied with `vmap` over the
  pair (one batched matmul per layer instead of two);
- ``separate bf16``: as the first, with bfloat16 compute and float32 parameters.

Also the raw XLA matmul ceiling (a chain of 1024x1024 matmuls) in float32 and bfloat16.
Passes are interleaved; medians.

    python -m benchmarks.levers          # writes benchmarks/results/levers-<machine>.json
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import flax.linen as nn
import jax
import jax.numpy as jnp
import numpy as np
import optax

from benchmarks.common import write_result
from benchmarks.throughput import matmul_ceiling
from vaco.provenance import machine_id

BATCH, IN, HIDDEN = 256, 14, 256


class Critic(nn.Module):
    dtype: Any = jnp.float32

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        for _ in range(2):
            x = nn.relu(nn.Dense(HIDDEN, dtype=self.dtype, param_dtype=jnp.float32)(x))
        out = nn.Dense(1, dtype=self.dtype, param_dtype=jnp.float32)(x)
        return out[..., 0].astype(jnp.float32)


def twin_step(layout: str, dtype: Any) -> tuple[Callable[[Any], Any], Any]:
    """One Adam step of the twin critics' squared error, and its initial carry."""
    net, opt = Critic(dtype), optax.adam(3e-4)
    x = jax.random.normal(jax.random.PRNGKey(0), (BATCH, IN))
    y = jax.random.normal(jax.random.PRNGKey(1), (BATCH,))
    keys = jnp.stack([jax.random.PRNGKey(2), jax.random.PRNGKey(3)])
    if layout == "stacked":
        params: Any = jax.vmap(lambda k: net.init(k, x))(keys)

        def loss(p: Any) -> jax.Array:
            q = jax.vmap(lambda one: net.apply(one, x))(p)
            return jnp.sum(jnp.mean((q - y) ** 2, axis=1))
    else:
        params = tuple(net.init(k, x) for k in keys)

        def loss(p: Any) -> jax.Array:
            return sum(jnp.mean((net.apply(one, x) - y) ** 2) for one in p)  # type: ignore[return-value]

    def step(carry: Any) -> Any:
        p, state = carry
        updates, state = opt.update(jax.grad(loss)(p), state, p)
        return optax.apply_updates(p, updates), state

    return step, (params, opt.init(params))


def steps_per_s(step: Callable[[Any], Any], carry: Any, inner: int, reps: int) -> float:
    @jax.jit
    def many(c: Any) -> Any:
        return jax.lax.scan(lambda c, _: (step(c), None), c, None, length=inner)[0]

    carry = many(carry)
    jax.block_until_ready(carry)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        carry = many(carry)
        jax.block_until_ready(carry)
        times.append(time.perf_counter() - t0)
    return inner / float(np.median(times))


CASES = {
    "separate f32": ("separate", jnp.float32),
    "stacked f32": ("stacked", jnp.float32),
    "separate bf16": ("separate", jnp.bfloat16),
}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--passes", type=int, default=5)
    parser.add_argument("--inner", type=int, default=200)
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args(argv)
    built = {name: twin_step(*case) for name, case in CASES.items()}
    passes: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(args.passes):
        for name, (step, carry) in built.items():
            passes[name].append(steps_per_s(step, carry, args.inner, args.reps))
    medians = {name: float(np.median(v)) for name, v in passes.items()}
    base = medians["separate f32"]
    for name, value in medians.items():
        print(f"twin critics, {name:<14}: {value:7.1f} steps/s ({value / base:.2f}x separate f32)")
    matmul = {
        "float32": matmul_ceiling(args.reps),
        "bfloat16": matmul_ceiling(args.reps, jnp.bfloat16),
    }
    print(
        f"XLA matmul chain: float32 {matmul['float32']:.0f}, bfloat16 {matmul['bfloat16']:.0f} GFLOP/s"
    )
    write_result(
        f"levers-{machine_id()}",
        {
            "backend": jax.default_backend(),
            "sizes": {"batch": BATCH, "input": IN, "hidden": HIDDEN},
            "twin_critic_steps_per_s": medians,
            "ratios_to_separate_f32": {k: v / base for k, v in medians.items()},
            "passes": passes,
            "matmul_chain_gflops": matmul,
        },
    )


if __name__ == "__main__":
    main()

"""Every random stream vaco uses, derived from the user's seed so that no two can meet.

A stream is named by a purpose (evaluation resets, recording resets, SAC's resets, a
behaviour policy's action noise) and indexed by the user's seed and a counter (episode,
part). `reset_seed` hashes the triple with `numpy.random.SeedSequence` into a 128-bit
Gymnasium reset seed, and `generator` gives a NumPy generator for it; arithmetic such as
``base + 1000 * seed + episode`` made seed 1's first episode seed 0's thousandth.
JAX keys inside training come from ``jax.random.PRNGKey(seed)`` and splits of it.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Stream(IntEnum):
    EVAL_RESET = 1
    RECORD_RESET = 2
    SAC_RESET = 3
    ACTION_NOISE = 4
    REFERENCE = 5


def reset_seed(stream: Stream, seed: int, index: int) -> int:
    """The reset seed of episode ``index`` in ``stream`` under user seed ``seed``."""
    words = np.random.SeedSequence([int(stream), seed, index]).generate_state(4, np.uint32)
    return sum(int(w) << (32 * i) for i, w in enumerate(words))


def generator(stream: Stream, seed: int, *index: int) -> np.random.Generator:
    """A NumPy generator of ``stream`` under ``seed`` (and sub-stream ``index``)."""
    return np.random.default_rng(np.random.SeedSequence([int(stream), seed, *index]))

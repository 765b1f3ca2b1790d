"""vaco: offline reinforcement learning in JAX, built around VACO.

VACO (value-aligned behaviour cloning via bi-level optimisation) trains a policy by weighted
behaviour cloning whose per-sample weights come from a meta-scoring network, tuned so that the
cloned policy maximises a learned Q-function.
"""

from vaco.blas import pin_kernels

pin_kernels()  # before NumPy loads: recordings are the same bytes on any x86-64 CPU

from vaco.errors import VacoError  # noqa: E402

__version__ = "0.1.0"
__all__ = ["VacoError", "__version__"]

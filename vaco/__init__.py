"""vaco: offline reinforcement learning in JAX, built around VACO.

VACO (value-aligned behaviour cloning via bi-level optimisation) trains a policy by weighted
behaviour cloning whose per-sample weights come from a meta-scoring network, tuned so that the
cloned policy maximises a learned Q-function.
"""

from vaco.errors import VacoError

__version__ = "0.1.0"
__all__ = ["VacoError", "__version__"]

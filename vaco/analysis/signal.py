"""What the one-step hypergradient rewards each sample for, before any meta network fits it.

VACO's meta network learns from ``dJ/dw_i = -(eta / B) <grad_phi J(phi'), grad_phi l_i(phi)>``
(`vaco.algos.vaco.hypergradient_closed_form`): a sample's weight grows when the preference
``p_i = <grad_phi J(phi'), grad_phi l_i(phi)>`` is positive. `batch_signals` computes that
preference for every sample of a batch at a given critic and policy, with uniform weights and
no meta network (as L2RW scores examples), and the variants that remove the part every sample
shares through the policy's tangent kernel:

- ``raw``: ``p_i`` itself (the paper's hypergradient);
- ``own``: the sample's own term only, ``<grad_phi J_i, grad_phi l_i>`` with ``J_i`` the
  outer objective at ``s_i`` alone (the diagonal of the kernel);
- ``centered``: ``p_i`` with the outer objective's action gradient centred by its batch mean
  (``J_c = J + mean_j g_bar . pi(s_j)``, ``g_bar`` the batch-mean ``dQ/da``), which removes the
  global tilt;
- ``cosine``: ``p_i / |grad_phi l_i|``, per-sample gradients normalised;
- ``l2rw``: ``max(p_i, 0)`` normalised over the batch, L2RW's rule;
- ``local``: ``(a_i - pi(s_i)) . grad_a Q(s_i, pi(s_i))``, the first-order advantage of the
  sample's action over the policy's at its own state (the own term with an identity kernel);
- ``weighted``: what ``outer_states="weighted"`` rewards, ``p_i`` plus the direct term of an
  outer objective averaged over the weighted states, ``Q(s_i, pi_phi'(s_i)) / (eta q_scale)``
  in ``p_i``'s units: the value of the sample's state under the stepped policy.

and the quantities they are judged against: the critic's ``Q(s, a)``, IQL's ``V(s)`` and
``Q - V``. `benchmarks/signal_study.py` correlates them with each other and with the
episodes' returns, and measures how well each separates expert rows from medium rows (AUROC).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp

from vaco.algos.bc import per_sample_bc_losses
from vaco.algos.vaco import action_gradient

SIGNALS = ("raw", "own", "centered", "cosine", "l2rw", "local", "weighted")
"""The per-sample hypergradient preferences `batch_signals` computes."""


def _dot(a: Any, b: Any) -> jax.Array:
    leaves = jax.tree_util.tree_map(lambda x, y: jnp.sum(x * y), a, b)
    return sum(jax.tree_util.tree_leaves(leaves), jnp.zeros(()))


def batch_signals(
    policy_apply: Callable[..., jax.Array],
    q_fn: Callable[[jax.Array, jax.Array], jax.Array],
    v_fn: Callable[[jax.Array], jax.Array],
    policy_params: Any,
    obs: jax.Array,
    actions: jax.Array,
    eta: float,
) -> dict[str, jax.Array]:
    """Every signal of `SIGNALS` and ``q``, ``v``, ``advantage`` for one batch (uniform
    weights, no outer noise, J divided by mean|Q| of the batch as VACO's default does)."""
    batch = obs.shape[0]
    q_data = q_fn(obs, actions)
    q_scale = jax.lax.stop_gradient(jnp.mean(jnp.abs(q_data)) + 1e-6)

    def bc_loss(params: Any) -> jax.Array:
        return jnp.mean(per_sample_bc_losses(policy_apply(params, obs), actions))

    phi_prime = jax.tree_util.tree_map(
        lambda p, g: p - eta * g, policy_params, jax.grad(bc_loss)(policy_params)
    )
    pi = policy_apply(policy_params, obs)
    grad_a = action_gradient(q_fn, obs, pi)
    g_bar = jax.lax.stop_gradient(jnp.mean(grad_a, axis=0))  # as VACO's meta_signal="centered"

    def outer(params: Any, centered: bool) -> jax.Array:
        pi = policy_apply(params, obs)
        q = q_fn(obs, pi)
        if centered:
            q = q - pi @ g_bar
        return -jnp.mean(q) / q_scale

    grad_j = jax.grad(lambda p: outer(p, False))(phi_prime)
    grad_jc = jax.grad(lambda p: outer(p, True))(phi_prime)

    def losses(params: Any) -> jax.Array:
        return per_sample_bc_losses(policy_apply(params, obs), actions)

    _, raw = jax.jvp(losses, (policy_params,), (grad_j,))
    _, centered = jax.jvp(losses, (policy_params,), (grad_jc,))

    def own_and_norm(o: jax.Array, a: jax.Array) -> tuple[jax.Array, jax.Array]:
        def loss_i(params: Any) -> jax.Array:
            return per_sample_bc_losses(policy_apply(params, o[None]), a[None])[0]

        def outer_i(params: Any) -> jax.Array:
            return -q_fn(o[None], policy_apply(params, o[None]))[0] / (batch * q_scale)

        g_l = jax.grad(loss_i)(policy_params)
        return _dot(jax.grad(outer_i)(phi_prime), g_l), jnp.sqrt(_dot(g_l, g_l))

    own, norms = jax.vmap(own_and_norm)(obs, actions)
    # -dJ/dw_i = (eta / B) p_i + Q(s_i, pi_phi'(s_i)) / (B q_scale) for J over weighted states
    state_value = q_fn(obs, policy_apply(phi_prime, obs)) / (eta * q_scale)
    clipped = jnp.maximum(raw, 0.0)
    v = v_fn(obs)
    return {
        "raw": raw,
        "own": own,
        "centered": centered,
        "cosine": raw / (norms + 1e-12),
        "l2rw": clipped / (jnp.sum(clipped) + 1e-12),
        "local": jnp.sum((actions - pi) * grad_a, axis=-1),
        "weighted": raw + state_value,
        "q": q_data,
        "v": v,
        "advantage": q_data - v,
    }

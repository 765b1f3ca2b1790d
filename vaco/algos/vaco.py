"""VACO: value-aligned behaviour cloning via bi-level optimisation (paper, Section 4).

Each piece next to its equation:

- meta-scoring network ``w_alpha(s, a, Q(s, a))`` -> `meta_inputs`, `MetaScorer`
- inner loop, Eq. 5 and 7: an Adam step of the policy on ``mean(w * ||pi(s) - a||^2)``
  with ``alpha`` fixed -> `PolicyPart.weighted_step`
- outer loop, Eq. 6, 8, 9: minimise ``J_pi = mean(-Q(s, pi_phi'(s + N(0, sigma))))`` over
  ``alpha``, where ``phi' = phi - eta * grad_phi J_BC^w(phi)`` is one differentiable step
  from the current policy (one-step differentiation, Appendix C) -> `virtual_step`,
  `outer_objective`, `hypergradient_autodiff`, `hypergradient_closed_form`
- Algorithm 1 (``schedule="two-phase"``): K1 IQL value steps, then K2 bi-level steps with the
  critic frozen. Algorithm 2 (``schedule="joint"``, Appendix J): value, policy and meta
  updates in every step.

The closed-form hypergradient: with ``l_i`` the per-sample BC loss and ``B`` the batch size,
``dJ/dw_i = -(eta / B) <grad_phi J(phi'), grad_phi l_i(phi)>``; one JVP of the per-sample
losses along ``grad_phi J`` gives all ``B`` inner products, and one VJP through the meta
network turns them into ``dJ/dalpha``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax

from vaco.algos.base import (
    Metrics,
    Net,
    Phase,
    apply_grads,
    init_net,
    make_optimizer,
    standardize,
    tree_rms,
)
from vaco.algos.bc import per_sample_bc_losses, weighted_bc_loss
from vaco.algos.configs import VACOConfig
from vaco.algos.iql import ValueAndPolicy, awr_weights
from vaco.algos.value import ValueState
from vaco.data.sampling import Batch
from vaco.errors import VacoError
from vaco.nets import MetaScorer, hidden_sizes


def meta_inputs(
    batch: Batch,
    q: jax.Array,
    cfg: VACOConfig,
    advantage: jax.Array | None = None,
    policy_advantage: jax.Array | None = None,
) -> jax.Array:
    """The meta network's input: the chosen subset of ``(s, a, Q)``, with
    ``meta_use_advantage`` ``Q - V``, and with ``meta_use_policy_advantage``
    ``Q(s, a) - Q(s, pi(s))``; Q is standardised over the batch, or divided by its mean
    magnitude, so its scale does not depend on the reward units, and each advantage is
    standardised over the batch."""
    parts = []
    if cfg.meta_use_state:
        parts.append(batch.observations)
    if cfg.meta_use_action:
        parts.append(batch.actions)
    if cfg.meta_use_q:
        q_in = {
            "standardized": lambda: standardize(q),
            "scaled": lambda: q / (jnp.mean(jnp.abs(q)) + 1e-6),
            "raw": lambda: q,
        }[cfg.meta_q_input]()
        parts.append(q_in[:, None])
    if cfg.meta_use_advantage:
        if advantage is None:
            raise VacoError("meta_use_advantage needs the critic's V")
        parts.append(standardize(advantage)[:, None])
    if cfg.meta_use_policy_advantage:
        if policy_advantage is None:
            raise VacoError("meta_use_policy_advantage needs the policy's Q(s, pi(s))")
        parts.append(standardize(policy_advantage)[:, None])
    return jax.lax.stop_gradient(jnp.concatenate(parts, axis=-1))


def noise_sigma(progress: jax.Array, cfg: VACOConfig) -> jax.Array:
    """sigma at ``progress`` in [0, 1] of the bi-level phase."""
    p = jnp.clip(progress, 0.0, 1.0)
    if cfg.noise_schedule == "linear":
        return cfg.noise_max * (1.0 - p)
    if cfg.noise_schedule == "cosine":
        return cfg.noise_max * 0.5 * (1.0 + jnp.cos(jnp.pi * p))
    return jnp.asarray(cfg.noise_max)


class InnerStep(NamedTuple):
    """The inner loop's loss, gradient and predictions at the current policy."""

    loss: jax.Array
    grads: Any
    pred: jax.Array


def inner_gradient(
    policy_apply: Callable[..., jax.Array], params: Any, batch: Batch, weights: jax.Array
) -> InnerStep:
    """``J_BC^w(phi)`` and ``grad_phi J_BC^w(phi)`` (Eq. 5, 7), differentiable in ``weights``."""

    def loss(p: Any) -> tuple[jax.Array, jax.Array]:
        pred = policy_apply(p, batch.observations)
        return weighted_bc_loss(pred, batch.actions, weights), pred

    (value, pred), grads = jax.value_and_grad(loss, has_aux=True)(params)
    return InnerStep(value, grads, pred)


def sgd_step(params: Any, grads: Any, eta: float) -> Any:
    return jax.tree_util.tree_map(lambda p, g: p - eta * g, params, grads)


def virtual_step(
    policy_apply: Callable[..., jax.Array],
    params: Any,
    batch: Batch,
    weights: jax.Array,
    eta: float,
) -> Any:
    """``phi' = phi - eta * grad_phi J_BC^w(phi)``: differentiable in ``weights``."""
    return sgd_step(params, inner_gradient(policy_apply, params, batch, weights).grads, eta)


WeightFn = Callable[[Any], jax.Array]


class OuterProblem(NamedTuple):
    """What the outer loop needs besides ``alpha`` and ``phi`` for one batch."""

    weight_fn: WeightFn
    """alpha -> the batch's weights."""
    policy_apply: Callable[..., jax.Array]
    q_fn: Callable[..., jax.Array]
    """(s, a) -> Q(s, a) of the frozen critic."""
    batch: Batch
    noisy_obs: jax.Array
    """s + N(0, sigma), the policy's input in the outer objective."""
    q_scale: jax.Array
    """Divisor of J (mean|Q| of the batch, or 1)."""
    eta: float
    """Size of the virtual inner step."""
    center: jax.Array | None = None
    """A batch-mean action gradient to remove from the objective (``meta_signal="centered"``)."""
    weighted_states: bool = False
    """Average the outer objective over the weighted batch (``outer_states="weighted"``)."""
    entropy: float = 0.0
    """``meta_entropy``'s tau: the weight of KL(weights || uniform) in the objective."""
    v: jax.Array | None = None
    """The frozen critic's V(s) of the batch, for ``action_advantage="value"`` and
    ``state_term="critic"``."""
    critic_state_term: bool = False
    """With ``weighted_states``, J's derivative in ``w_i`` holds ``-V(s_i)`` (``v``), not
    ``-Q(s_i, pi(s_i + noise))`` (``state_term="critic"``)."""


def weight_kl(weights: jax.Array) -> jax.Array:
    """``mean(w log w)`` of weights with mean 1: their KL divergence from uniform weights."""
    return jnp.mean(weights * jnp.log(weights))


def critic_v(problem: OuterProblem) -> jax.Array:
    """The frozen critic's V(s) of the batch (``problem.v``), or a one-line error."""
    if problem.v is None:
        raise VacoError(
            "action_advantage=value and state_term=critic: the problem needs the critic's V"
        )
    return problem.v


def outer_objective(problem: OuterProblem, params: Any, weights: jax.Array) -> jax.Array:
    """Eq. 6's upper objective: ``mean(-Q(s, pi(s + noise))) / q_scale``; with a ``center``
    ``g``, ``mean(-(Q(s, pi) - g . pi)) / q_scale``, whose action gradient has batch mean 0.
    With ``weighted_states`` the mean runs over the weighted batch, ``mean(-w * Q) / q_scale``
    (the weights normalised to mean 1), so J also depends on ``weights`` directly. With
    ``critic_state_term`` J keeps that value, but its derivative in ``w_i`` holds the frozen
    critic's ``-V(s_i)`` in place of ``-Q(s_i, pi(s_i + noise))``. With an ``entropy`` tau,
    ``tau * s * mean(w log w)`` is added (`weight_kl`), ``s`` the spread of that state term
    (``std(Q)`` or ``std(V)``) over ``q_scale``."""
    actions = problem.policy_apply(params, problem.noisy_obs)
    q = problem.q_fn(problem.batch.observations, actions)
    if problem.center is not None:
        q = q - actions @ problem.center
    state_term = critic_v(problem) if problem.critic_state_term else q
    if not problem.weighted_states:
        averaged = q
    elif problem.critic_state_term:
        held = jax.lax.stop_gradient(weights)
        averaged = held * q + (weights - held) * state_term
    else:
        averaged = weights * q
    objective = -jnp.mean(averaged) / problem.q_scale
    if problem.entropy:
        spread = jax.lax.stop_gradient(jnp.std(state_term)) / problem.q_scale
        objective = objective + problem.entropy * spread * weight_kl(weights)
    return objective


def action_gradient(
    q_fn: Callable[[jax.Array, jax.Array], jax.Array], obs: jax.Array, actions: jax.Array
) -> jax.Array:
    """``grad_a Q(s, a)`` of every row, at that row's ``actions``."""
    return jax.grad(lambda a: jnp.sum(q_fn(obs, a)))(actions)


def first_order_advantage(
    q_fn: Callable[[jax.Array, jax.Array], jax.Array],
    obs: jax.Array,
    actions: jax.Array,
    pi: jax.Array,
) -> jax.Array:
    """``(a - pi(s)) . grad_a Q(s, pi(s))``: each sample's action over the policy's, to first
    order (what the one-step hypergradient rewards with an identity kernel)."""
    return jnp.sum((actions - pi) * action_gradient(q_fn, obs, pi), axis=-1)


def batch_mean_action_gradient(problem: OuterProblem, params: Any) -> jax.Array:
    """``mean_j grad_a Q(s_j, pi(s_j + noise))`` at ``params``, with no gradient."""
    actions = problem.policy_apply(params, problem.noisy_obs)
    grad_a = action_gradient(problem.q_fn, problem.batch.observations, actions)
    return jax.lax.stop_gradient(jnp.mean(grad_a, axis=0))


def hypergradient_autodiff(
    problem: OuterProblem, meta_params: Any, policy_params: Any
) -> tuple[jax.Array, Any, InnerStep]:
    """Reference: differentiate ``J(phi'(alpha))`` through the unrolled virtual step.

    Returns ``(J, dJ/dalpha, inner step at phi)``.
    """
    p = problem

    def objective(alpha: Any) -> jax.Array:
        weights = p.weight_fn(alpha)
        phi_prime = virtual_step(p.policy_apply, policy_params, p.batch, weights, p.eta)
        return outer_objective(p, phi_prime, weights)

    value, grad_alpha = jax.value_and_grad(objective)(meta_params)
    weights = jax.lax.stop_gradient(p.weight_fn(meta_params))
    return value, grad_alpha, inner_gradient(p.policy_apply, policy_params, p.batch, weights)


def hypergradient_closed_form(
    problem: OuterProblem, meta_params: Any, policy_params: Any
) -> tuple[jax.Array, Any, InnerStep]:
    """``dJ/dalpha = sum_i -(eta / B) <grad J(phi'), grad l_i(phi)> dw_i/dalpha`` (one JVP, one VJP),
    plus ``sum_i dJ/dw_i dw_i/dalpha`` at fixed ``phi'`` when J averages over weighted states.

    Returns ``(J, dJ/dalpha, inner step at phi)``; the inner gradient is the one the real
    policy step reuses, so it is computed once.
    """
    p = problem
    weights, weight_vjp = jax.vjp(p.weight_fn, meta_params)
    inner = inner_gradient(p.policy_apply, policy_params, p.batch, weights)
    phi_prime = sgd_step(policy_params, inner.grads, p.eta)
    value, (grad_j, direct) = jax.value_and_grad(
        lambda params, w: outer_objective(p, params, w), argnums=(0, 1)
    )(phi_prime, weights)

    def losses(params: Any) -> jax.Array:
        return per_sample_bc_losses(p.policy_apply(params, p.batch.observations), p.batch.actions)

    _, inner_products = jax.jvp(losses, (policy_params,), (grad_j,))
    cotangent = -(p.eta / weights.shape[0]) * inner_products + direct
    (grad_alpha,) = weight_vjp(cotangent)
    return value, grad_alpha, inner


def hypergradient_local(
    problem: OuterProblem, meta_params: Any, policy_params: Any
) -> tuple[jax.Array, Any, InnerStep]:
    """``meta_signal="local"``: the hypergradient with the policy's tangent kernel replaced by
    the identity, so a sample's BC step moves the policy at its own state only. Then
    ``dJ/dw_i = -(2 eta / B^2) (a_i - pi(s_i)) . grad_a Q(s_i, pi(s_i)) / q_scale``, the
    first-order advantage of the sample's action over the policy's at ``s_i`` (clean states:
    the outer noise does not enter). Returns ``(J at phi', dJ/dalpha, inner step at phi)``."""
    p = problem
    weights, weight_vjp = jax.vjp(p.weight_fn, meta_params)
    inner = inner_gradient(p.policy_apply, policy_params, p.batch, weights)
    obs, actions = p.batch.observations, p.batch.actions
    advantage = first_order_advantage(p.q_fn, obs, actions, inner.pred) / p.q_scale
    batch = weights.shape[0]
    value, direct = jax.value_and_grad(
        lambda w: outer_objective(p, sgd_step(policy_params, inner.grads, p.eta), w)
    )(weights)
    (grad_alpha,) = weight_vjp(-(2.0 * p.eta / batch**2) * advantage + direct)
    return value, grad_alpha, inner


def exact_advantage(
    q_fn: Callable[[jax.Array, jax.Array], jax.Array],
    obs: jax.Array,
    actions: jax.Array,
    pi: jax.Array,
) -> jax.Array:
    """``Q(s, a) - Q(s, pi(s))``: each sample's action over the policy's, not linearised."""
    return q_fn(obs, actions) - q_fn(obs, pi)


def value_advantage(problem: OuterProblem, pi: jax.Array) -> jax.Array:
    """``Q(s, a) - V(s)``: IQL's advantage, over the frozen critic's V (``problem.v``), not
    over the policy's action ``pi``."""
    return problem.q_fn(problem.batch.observations, problem.batch.actions) - critic_v(problem)


ADVANTAGES: dict[str, Callable[[OuterProblem, jax.Array], jax.Array]] = {
    "first-order": lambda p, pi: first_order_advantage(
        p.q_fn, p.batch.observations, p.batch.actions, pi
    ),
    "exact": lambda p, pi: exact_advantage(p.q_fn, p.batch.observations, p.batch.actions, pi),
    "value": value_advantage,
}
"""``action_advantage`` -> (problem, pi(s) of the batch) -> each sample's advantage."""


def action_term_cotangent(
    problem: OuterProblem,
    policy_params: Any,
    pred: jax.Array,
    scale: float,
    advantage_of: str = "first-order",
) -> jax.Array:
    """``action_term``'s addition to ``dJ/dw``: ``-c A_i / (B q_scale)`` with ``A_i`` the
    advantage (`ADVANTAGES[advantage_of]`) of sample ``i``'s action over ``pred = pi(s_i)``
    (or over the critic's V, `value_advantage`), and ``c`` the batch's
    ``std(Q(s, pi(s + noise))) / std(A)`` times ``scale`` (``std(V) / std(A)`` with
    ``critic_state_term``), so the term has the spread of the weighted objective's direct
    term, ``-Q(s_i, pi(s_i)) / (B q_scale)`` (or ``-V(s_i) / (B q_scale)``). No gradient."""
    p = problem
    obs = p.batch.observations
    advantage = ADVANTAGES[advantage_of](p, pred)
    if p.critic_state_term:
        state_value = critic_v(p)
    else:
        state_value = p.q_fn(obs, p.policy_apply(policy_params, p.noisy_obs))
    c = scale * jnp.std(state_value) / (jnp.std(advantage) + 1e-12)
    return jax.lax.stop_gradient(-c * advantage / (advantage.shape[0] * p.q_scale))


Hypergradient = Callable[[OuterProblem, Any, Any], tuple[jax.Array, Any, InnerStep]]


def with_action_term(
    hypergradient: Hypergradient, scale: float, advantage_of: str = "first-order"
) -> Hypergradient:
    """``hypergradient`` with `action_term_cotangent` added to its ``dJ/dw`` (``action_term``)."""

    def combined(
        problem: OuterProblem, meta_params: Any, policy_params: Any
    ) -> tuple[jax.Array, Any, InnerStep]:
        value, grad_alpha, inner = hypergradient(problem, meta_params, policy_params)
        _, weight_vjp = jax.vjp(problem.weight_fn, meta_params)
        extra_cotangent = action_term_cotangent(
            problem, policy_params, inner.pred, scale, advantage_of
        )
        (extra,) = weight_vjp(extra_cotangent)
        return value, jax.tree_util.tree_map(jnp.add, grad_alpha, extra), inner

    return combined


HYPERGRADIENTS = {"closed-form": hypergradient_closed_form, "autodiff": hypergradient_autodiff}


class VACOState(NamedTuple):
    critic: ValueState
    policy: Net
    meta: Net
    """The meta-scoring network ``w_alpha``."""
    bilevel_step: jax.Array
    """Bi-level steps so far (they set the noise schedule and the meta cadence)."""


class VACO(ValueAndPolicy):
    name = "vaco"
    frozen_representation_phases = ("bilevel",)
    """Algorithm 1's bi-level phase keeps the critic, and so a pixel encoder, fixed."""

    def __init__(self, config: VACOConfig, obs_dim: int, act_dim: int) -> None:
        if config.meta_every < 1 or config.meta_steps < 1:
            raise VacoError("meta_every and meta_steps must be at least 1")
        if config.action_term < 0.0:
            raise VacoError(f"action_term must be 0 or more (got {config.action_term})")
        if config.meta_entropy < 0.0:
            raise VacoError(f"meta_entropy must be 0 or more (got {config.meta_entropy})")
        if config.weight_ratio <= 1.0:
            raise VacoError(f"weight_ratio must be above 1 (got {config.weight_ratio})")
        if config.state_term == "critic" and config.outer_states != "weighted":
            raise VacoError(
                "state_term=critic sets the weighted objective's state term; "
                "give outer_states=weighted with it"
            )
        if config.meta_center_by != "mean" and not config.meta_center_logits:
            raise VacoError(
                "meta_center_by says what meta_center_logits subtracts; "
                "give meta_center_logits=true with it"
            )
        if config.meta_prior == "awr" and config.meta_output != "bounded":
            raise VacoError(
                "meta_prior=awr learns a bounded correction to IQL's weights; "
                "give meta_output=bounded with it"
            )
        if not (config.meta_use_state or config.meta_use_action or config.meta_use_q):
            raise VacoError("the meta network needs at least one input; keep one of meta_use_*")
        super().__init__(config, obs_dim, act_dim)
        self.config = config
        self.meta = MetaScorer(
            hidden_sizes(config.hidden, config.n_layers),
            config.meta_output,
            config.weight_ratio,
            config.meta_center_logits,
            config.meta_center_by,
            zero_init=config.meta_prior == "awr",
        )
        self.needs_v = config.action_advantage == "value" or config.state_term == "critic"
        self.meta_opt = make_optimizer(config.meta_lr, config.meta_adam_eps, config.weight_decay)
        self.meta_in_dim = (
            obs_dim * config.meta_use_state
            + act_dim * config.meta_use_action
            + int(config.meta_use_q)
            + int(config.meta_use_advantage)
            + int(config.meta_use_policy_advantage)
        )

    def init(self, key: jax.Array) -> VACOState:
        kv, kp, km = jax.random.split(key, 3)
        meta_params = self.meta.init(km, jnp.zeros((1, self.meta_in_dim)))
        return VACOState(
            critic=self.value.init(kv, self.obs_dim, self.act_dim),
            policy=self.policy.init(kp, self.obs_dim),
            meta=init_net(self.meta_opt, meta_params),
            bilevel_step=jnp.zeros((), jnp.int32),
        )

    def weight_fn(self, state: VACOState, batch: Batch, q: jax.Array) -> WeightFn:
        """The weights of ``batch``, whose frozen-critic Q is ``q``, as a function of the meta
        parameters: the meta network's output on its inputs (`meta_inputs`), with
        ``meta_prior=awr`` times IQL's weights ``min(exp(beta (q - V)), max)``."""
        cfg = self.config
        advantage = self.advantage(state, batch, q)
        x = meta_inputs(batch, q, cfg, advantage, self.policy_advantage(state, batch, q))
        prior = None
        if cfg.meta_prior == "awr":
            assert advantage is not None
            prior = awr_weights(advantage, cfg.meta_prior_beta, cfg.meta_prior_max)

        def weights(meta_params: Any) -> jax.Array:
            w = self.meta.apply(meta_params, x)
            if prior is not None:
                w = w * prior
            return w / jnp.mean(w) if self.config.normalize_weights else w

        return weights

    def q_fn(self, critic_params: Any) -> Callable[[jax.Array, jax.Array], jax.Array]:
        return lambda obs, act: self.value.min_q(critic_params, obs, act)

    def bilevel_update(
        self, state: VACOState, batch: Batch, key: jax.Array, total: int
    ) -> tuple[VACOState, Metrics]:
        cfg = self.config
        if cfg.hypergradient not in HYPERGRADIENTS:
            raise VacoError(
                f"hypergradient={cfg.hypergradient!r} is chosen when a run starts (vaco.loop.tuning); "
                f"give one of {', '.join(HYPERGRADIENTS)} to build VACO's update directly"
            )
        critic_params = jax.lax.stop_gradient(state.critic.q.params)
        q_fn = self.q_fn(critic_params)
        q_data = q_fn(batch.observations, batch.actions)
        weight_fn = self.weight_fn(state, batch, q_data)
        sigma = noise_sigma(state.bilevel_step / max(total, 1), cfg)
        obs_std = jax.lax.stop_gradient(jnp.std(batch.observations, axis=0))
        noisy_obs = batch.observations + sigma * obs_std * jax.random.normal(
            key, batch.observations.shape
        )
        q_scale = jnp.mean(jnp.abs(q_data)) + 1e-6 if cfg.outer_q_normalize else jnp.asarray(1.0)
        q_scale = jax.lax.stop_gradient(q_scale)

        meta_params = state.meta.params
        problem = OuterProblem(
            weight_fn,
            self.policy.net.apply,
            q_fn,
            batch,
            noisy_obs,
            q_scale,
            cfg.virtual_lr,
            weighted_states=cfg.outer_states == "weighted",
            entropy=cfg.meta_entropy,
            v=self.state_value(state, batch) if self.needs_v else None,
            critic_state_term=cfg.state_term == "critic",
        )
        if cfg.meta_signal == "centered":
            center = batch_mean_action_gradient(problem, state.policy.params)
            problem = problem._replace(center=center)
        hypergradient: Hypergradient = (
            hypergradient_local if cfg.meta_signal == "local" else HYPERGRADIENTS[cfg.hypergradient]
        )
        if cfg.action_term:
            hypergradient = with_action_term(hypergradient, cfg.action_term, cfg.action_advantage)
        outer, grad_alpha, inner = hypergradient(problem, meta_params, state.policy.params)
        weights = jax.lax.stop_gradient(weight_fn(meta_params))
        # Inner loop (Eq. 7): an Adam step with alpha fixed, reusing the gradient of J_BC^w at
        # phi_{t-1}. Outer loop (Eq. 9): the hypergradient was taken at the same phi_{t-1}, the
        # starting point Eq. 8 differentiates from.
        policy_params = state.policy.params
        policy = self.policy.step_with_grads(state.policy, inner.grads, total)
        meta = apply_grads(self.meta_opt, state.meta, grad_alpha)
        for _ in range(cfg.meta_steps - 1):
            _, grad_more, _ = hypergradient(problem, meta.params, policy_params)
            meta = apply_grads(self.meta_opt, meta, grad_more)
        if cfg.meta_every > 1:
            due = state.bilevel_step % cfg.meta_every == 0
            meta = jax.tree_util.tree_map(
                lambda new, old: jnp.where(due, new, old), meta, state.meta
            )
        rms = tree_rms(grad_alpha)
        metrics = {
            "weighted_bc_loss": inner.loss,
            "outer_q": -outer * q_scale,
            "bc_mse": jnp.mean(per_sample_bc_losses(inner.pred, batch.actions)),
            "weight_mean": jnp.mean(weights),
            "weight_std": jnp.std(weights),
            "weight_min": jnp.min(weights),
            "weight_max": jnp.max(weights),
            "weight_ess": jnp.sum(weights) ** 2 / (weights.shape[0] * jnp.sum(weights**2)),
            "hypergrad_norm": optax.global_norm(grad_alpha),
            "hypergrad_rms": rms,
            "hypergrad_rms_over_eps": rms / cfg.meta_adam_eps,
            "sigma": sigma,
        }
        new = VACOState(state.critic, policy, meta, state.bilevel_step + 1)
        return new, metrics

    def phases(self, steps: int) -> list[Phase[VACOState]]:
        if self.config.schedule == "joint":

            def joint(state: VACOState, batch: Batch, key: jax.Array) -> tuple[VACOState, Metrics]:
                state, value_metrics = self.value_update(state, batch, key)
                state, bilevel_metrics = self.bilevel_update(state, batch, key, steps)
                return state, {**value_metrics, **bilevel_metrics}

            return [Phase("joint", steps, joint)]

        def bilevel(state: VACOState, batch: Batch, key: jax.Array) -> tuple[VACOState, Metrics]:
            return self.bilevel_update(state, batch, key, steps)

        k1 = self.config.value_steps or steps
        return [
            Phase("value", k1, self.value_update, evaluates=False),
            Phase("bilevel", steps, bilevel),
        ]

    def advantage(self, state: VACOState, batch: Batch, q: jax.Array) -> jax.Array | None:
        """``q - V(s)`` (``q`` the frozen critic's Q of the batch) when the meta network reads
        it or ``meta_prior=awr`` weighs by it, else None."""
        if not (self.config.meta_use_advantage or self.config.meta_prior == "awr"):
            return None
        return q - self.state_value(state, batch)

    def state_value(self, state: VACOState, batch: Batch) -> jax.Array:
        """The frozen critic's ``V(s)`` of the batch."""
        v_params = jax.lax.stop_gradient(state.critic.v.params)
        return self.value.value.apply(v_params, batch.observations)

    def policy_advantage(self, state: VACOState, batch: Batch, q: jax.Array) -> jax.Array | None:
        """``q - Q(s, pi(s))`` (the frozen critic, the current policy) when the meta network
        reads it, else None."""
        if not self.config.meta_use_policy_advantage:
            return None
        critic_params = jax.lax.stop_gradient(state.critic.q.params)
        pi = self.policy.net.apply(state.policy.params, batch.observations)
        return q - self.value.min_q(critic_params, batch.observations, pi)

    def weights_for(self, state: VACOState, batch: Batch) -> jax.Array:
        """The learned weights of a batch (for analysis; not used at test time)."""
        q = self.value.min_q(state.critic.q.params, batch.observations, batch.actions)
        return self.weight_fn(state, batch, q)(state.meta.params)

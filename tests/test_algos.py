"""Tier 1: each loss against a hand-computed value, and the VACO hypergradient three ways."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from vaco.algos import ALGORITHMS, make_algorithm, make_config
from vaco.algos.bc import bc_loss, per_sample_bc_losses, weighted_bc_loss
from vaco.algos.configs import WeightedBCConfig
from vaco.algos.iql import awr_weights
from vaco.algos.td3 import td3_actor_loss, td3bc_actor_loss
from vaco.algos.vaco import (
    OuterProblem,
    VACOConfig,
    action_term_cotangent,
    batch_mean_action_gradient,
    hypergradient_autodiff,
    hypergradient_closed_form,
    hypergradient_local,
    meta_inputs,
    noise_sigma,
    outer_objective,
    virtual_step,
    with_action_term,
)
from vaco.algos.value import expectile_loss, td_target, twin_q_loss
from vaco.algos.weighted import (
    WeightedBC,
    floor_to_ratio,
    state_advantage_weights,
    value_weights,
)
from vaco.data.sampling import Batch
from vaco.errors import VacoError
from vaco.nets import MetaScorer, Policy, TwinQ


def test_expectile_loss() -> None:
    assert float(expectile_loss(jnp.array([1.0, -2.0]), 0.7)) == pytest.approx(
        (0.7 * 1 + 0.3 * 4) / 2
    )


def test_bc_losses() -> None:
    pred = jnp.array([[0.0, 0.0], [1.0, 1.0]])
    act = jnp.array([[1.0, 0.0], [0.0, 0.0]])
    assert np.allclose(per_sample_bc_losses(pred, act), [1.0, 2.0])
    assert float(bc_loss(pred, act)) == pytest.approx(1.5)
    assert float(weighted_bc_loss(pred, act, jnp.array([2.0, 1.0]))) == pytest.approx(2.0)


def test_td_target_and_twin_q_loss() -> None:
    batch = Batch(
        jnp.zeros((2, 1)),
        jnp.zeros((2, 1)),
        jnp.array([1.0, 1.0]),
        jnp.zeros((2, 1)),
        jnp.array([0.0, 1.0]),
    )
    assert np.allclose(td_target(batch, jnp.array([2.0, 2.0]), 0.99), [2.98, 1.0])
    loss = twin_q_loss(jnp.array([1.0, 2.0]), jnp.array([0.0, 0.0]), jnp.array([1.0, 1.0]))
    assert float(loss) == pytest.approx(1.5)


def test_awr_and_value_weights() -> None:
    w = awr_weights(jnp.array([1.0, 0.0, 2.0]), beta=3.0, max_weight=100.0)
    assert np.allclose(w, [np.exp(3.0), 1.0, 100.0], rtol=1e-6)
    assert np.allclose(value_weights(jnp.array([1.0, -1.0, 2.0]), 100.0), [0.75, 0.0, 1.5])
    assert np.allclose(floor_to_ratio(w, 100.0, 20.0), [np.exp(3.0), 5.0, 100.0], rtol=1e-6)
    with pytest.raises(VacoError, match="awr and state-advantage"):
        WeightedBC(WeightedBCConfig(weighting="value", weight_ratio=20.0), 3, 1)


def test_state_advantage_weights_rank_states_and_actions_within_their_bound() -> None:
    v = jnp.array([0.0, 1.0, 2.0, 3.0, 4.0])
    adv = jnp.array([1.0, 1.0, -1.0, 0.0, 0.0])
    w = np.asarray(state_advantage_weights(v, adv, 2.0, 1.0, 0.0))
    z = lambda x: (x - x.mean()) / x.std()  # noqa: E731
    expected = np.exp(2.0 * z(np.asarray(v)) + z(np.asarray(adv)))
    assert np.allclose(w, expected / expected.mean(), rtol=1e-5)
    bounded = np.asarray(state_advantage_weights(v, adv, 4.0, 4.0, 20.0))
    assert bounded.mean() == pytest.approx(1.0) and bounded.max() / bounded.min() <= 20.0 + 1e-3
    assert bounded.max() / bounded.min() == pytest.approx(20.0, rel=1e-4)  # the bound binds
    assert np.all(np.diff(np.asarray(state_advantage_weights(v, 0 * adv, 1.0, 1.0, 0.0))) > 0)


def test_td3_actor_losses() -> None:
    q = jnp.array([1.0, 3.0])
    pred, act = jnp.array([[0.5], [0.0]]), jnp.array([[0.0], [0.0]])
    assert float(td3_actor_loss(q)) == pytest.approx(-2.0)
    # lambda = 2.5 / mean|q| = 1.25; BC term = mean((pred - a)^2) = 0.125
    assert float(td3bc_actor_loss(q, pred, act, 2.5)) == pytest.approx(-1.25 * 2.0 + 0.125)


def test_noise_schedules() -> None:
    cfg = VACOConfig()
    assert float(noise_sigma(jnp.asarray(0.25), cfg)) == pytest.approx(0.75)
    cos = VACOConfig(noise_schedule="cosine", noise_max=2.0)
    assert float(noise_sigma(jnp.asarray(0.5), cos)) == pytest.approx(1.0)
    assert float(noise_sigma(jnp.asarray(1.0), cfg)) == pytest.approx(0.0)


def test_meta_inputs_select_and_standardise() -> None:
    batch = Batch(
        jnp.ones((4, 3)), jnp.zeros((4, 2)), jnp.zeros(4), jnp.zeros((4, 3)), jnp.zeros(4)
    )
    q = jnp.array([1.0, 2.0, 3.0, 4.0])
    assert meta_inputs(batch, q, VACOConfig()).shape == (4, 6)
    x = meta_inputs(batch, q, VACOConfig(meta_use_state=False, meta_use_action=False))
    assert x.shape == (4, 1) and float(jnp.mean(x)) == pytest.approx(0.0, abs=1e-6)
    assert float(jnp.std(x)) == pytest.approx(1.0, abs=1e-4)
    # Q - V joins as one more standardised column, and needs the critic's V
    with_adv = VACOConfig(meta_use_advantage=True)
    x = meta_inputs(batch, q, with_adv, jnp.array([0.0, 1.0, 0.0, -1.0]))
    assert x.shape == (4, 7) and float(jnp.std(x[:, -1])) == pytest.approx(1.0, abs=1e-4)
    with pytest.raises(VacoError, match="needs the critic's V"):
        meta_inputs(batch, q, with_adv)
    algo = make_algorithm("vaco", 3, 2, {"hidden": 8, "meta_use_advantage": True})
    state = algo.init(jax.random.PRNGKey(0))
    assert algo.weights_for(state, batch).shape == (4,)
    # Q(s, a) - Q(s, pi(s)) joins the same way, from the run's own critic and policy
    with_padv = VACOConfig(meta_use_policy_advantage=True)
    x = meta_inputs(batch, q, with_padv, policy_advantage=jnp.array([3.0, 3.0, 1.0, 1.0]))
    assert x.shape == (4, 7) and float(x[0, -1]) == pytest.approx(1.0, abs=1e-4)
    with pytest.raises(VacoError, match="needs the policy's"):
        meta_inputs(batch, q, with_padv)
    algo = make_algorithm("vaco", 3, 2, {"hidden": 8, "meta_use_policy_advantage": True})
    state = algo.init(jax.random.PRNGKey(0))
    k1, k2 = jax.random.split(jax.random.PRNGKey(1))
    obs, act = jax.random.normal(k1, (4, 3)), jnp.tanh(jax.random.normal(k2, (4, 2)))
    varied = Batch(obs, act, jnp.zeros(4), obs, jnp.zeros(4))
    q_fn = algo.q_fn(state.critic.q.params)
    by_hand = q_fn(obs, act) - q_fn(obs, algo.act(state, obs))
    got = algo.policy_advantage(state, varied, q_fn(obs, act))
    assert got is not None and jnp.allclose(got, by_hand, atol=1e-6)
    assert float(jnp.max(jnp.abs(by_hand))) > 0.0
    assert algo.weights_for(state, varied).shape == (4,)


def _hyper_problem(
    key: jax.Array, hidden: int = 8, eta: float = 1e-3
) -> tuple[OuterProblem, object, object]:
    obs_dim, act_dim, b = 3, 2, 16
    k = jax.random.split(key, 6)
    policy, critic, meta = (
        Policy((hidden, hidden), act_dim),
        TwinQ((hidden, hidden)),
        MetaScorer((hidden, hidden)),
    )
    obs = jax.random.normal(k[0], (b, obs_dim))
    batch = Batch(
        obs, jnp.tanh(jax.random.normal(k[1], (b, act_dim))), jnp.zeros(b), obs, jnp.zeros(b)
    )
    phi = policy.init(k[2], obs)
    theta = critic.init(k[3], obs, batch.actions)
    x = jnp.concatenate([obs, batch.actions], axis=-1)
    alpha = meta.init(k[4], x)
    noisy = obs + 0.3 * jax.random.normal(k[5], obs.shape)

    def q_fn(s: jax.Array, a: jax.Array) -> jax.Array:
        q1, q2 = critic.apply(theta, s, a)
        return jnp.minimum(q1, q2)

    def weight_fn(params: object) -> jax.Array:
        w = meta.apply(params, x)
        return w / jnp.mean(w)

    return (
        OuterProblem(weight_fn, policy.apply, q_fn, batch, noisy, jnp.asarray(1.0), eta),
        alpha,
        phi,
    )


def test_hypergradient_closed_form_matches_autodiff() -> None:
    for eta, weighted, entropy in (
        (1e-3, False, 0.0),
        (0.1, False, 0.0),
        (1e-3, True, 0.0),
        (1e-3, True, 0.5),
    ):
        problem, alpha, phi = _hyper_problem(jax.random.PRNGKey(0), hidden=32, eta=eta)
        problem = problem._replace(weighted_states=weighted, entropy=entropy)
        v1, g1, i1 = hypergradient_autodiff(problem, alpha, phi)
        v2, g2, i2 = hypergradient_closed_form(problem, alpha, phi)
        assert float(v1) == pytest.approx(float(v2), rel=1e-6)
        assert float(i1.loss) == pytest.approx(float(i2.loss), rel=1e-6)
        a, b = jax.flatten_util.ravel_pytree(g1)[0], jax.flatten_util.ravel_pytree(g2)[0]
        assert float(jnp.linalg.norm(a)) > 0
        assert float(jnp.linalg.norm(a - b) / jnp.linalg.norm(a)) < 1e-5


def test_critic_state_term_swaps_the_direct_term_for_the_frozen_v() -> None:
    """``state_term="critic"``: J and its gradient through phi' are unchanged, and dJ/dalpha
    moves by the weights' VJP of ``-(V(s_i) - Q(s_i, pi_phi'(s_i + noise))) / (B q_scale)``,
    in both hypergradient forms; the action term's spread follows std(V)."""
    problem, alpha, phi = _hyper_problem(jax.random.PRNGKey(7), hidden=32, eta=1e-2)
    obs, b = problem.batch.observations, problem.batch.observations.shape[0]
    v = 3.0 * jnp.sin(obs[:, 0]) + obs[:, 1]
    policy = problem._replace(weighted_states=True, q_scale=jnp.asarray(2.0), v=v)
    critic = policy._replace(critic_state_term=True)
    weights = policy.weight_fn(alpha)
    phi_prime = virtual_step(policy.policy_apply, phi, policy.batch, weights, policy.eta)
    q_prime = policy.q_fn(obs, policy.policy_apply(phi_prime, policy.noisy_obs))
    _, vjp = jax.vjp(policy.weight_fn, alpha)
    (shift,) = vjp(-(v - q_prime) / (b * 2.0))
    for form in (hypergradient_autodiff, hypergradient_closed_form):
        v0, g0, _ = form(policy, alpha, phi)
        v1, g1, _ = form(critic, alpha, phi)
        assert float(v1) == pytest.approx(float(v0), rel=1e-6)
        x, y, z = (jax.flatten_util.ravel_pytree(g)[0] for g in (g1, g0, shift))
        assert float(jnp.linalg.norm(z)) > 0.1 * float(jnp.linalg.norm(y))
        assert float(jnp.linalg.norm(x - y - z) / jnp.linalg.norm(z)) < 1e-4
    pred = policy.policy_apply(phi, obs)
    term = action_term_cotangent(critic, phi, pred, 1.0, "value")
    assert float(jnp.std(term)) == pytest.approx(float(jnp.std(v) / (b * 2.0)), rel=1e-4)
    with pytest.raises(VacoError, match="outer_states=weighted"):
        make_algorithm("vaco", 3, 2, {"state_term": "critic", "outer_states": "data"})


def test_meta_entropy_makes_the_weighted_objectives_optimum_exp_of_q() -> None:
    """``meta_entropy`` tau: over mean-1 weights, ``J = -mean(w Q) / q_scale + tau s mean(w log
    w)`` (``s = std(Q) / q_scale``) is stationary at ``w`` proportional to ``exp(Q / (tau
    std(Q)))``, and not at uniform weights; without it J is linear in ``w``."""
    problem, _, phi = _hyper_problem(jax.random.PRNGKey(6), hidden=16, eta=1e-3)
    tau = 0.7
    problem = problem._replace(weighted_states=True, entropy=tau, q_scale=jnp.asarray(3.0))
    q = problem.q_fn(problem.batch.observations, problem.policy_apply(phi, problem.noisy_obs))
    b = q.shape[0]

    def objective(logits: jax.Array) -> jax.Array:
        return outer_objective(problem, phi, b * jax.nn.softmax(logits))

    at_optimum = jax.grad(objective)(q / (tau * jnp.std(q)))
    at_uniform = jax.grad(objective)(jnp.zeros(b))
    assert float(jnp.max(jnp.abs(at_optimum))) < 1e-4 * float(jnp.max(jnp.abs(at_uniform)))
    with pytest.raises(VacoError, match="meta_entropy"):
        make_algorithm("vaco", 3, 2, {"meta_entropy": -1.0})


def test_centered_and_local_meta_signals() -> None:
    problem, alpha, phi = _hyper_problem(jax.random.PRNGKey(3), hidden=32, eta=1e-3)
    # centered: the outer objective's action gradient has batch mean 0, and both forms agree
    center = batch_mean_action_gradient(problem, phi)
    centered = problem._replace(center=center)
    obs = problem.batch.observations
    grad_a = jax.grad(
        lambda a: jnp.sum(problem.q_fn(obs, a) - a @ center)  # type: ignore[operator]
    )(problem.policy_apply(phi, problem.noisy_obs))
    assert float(jnp.abs(grad_a.mean(axis=0)).max()) < 1e-5 < float(jnp.abs(center).max())
    _, g1, _ = hypergradient_autodiff(centered, alpha, phi)
    _, g2, _ = hypergradient_closed_form(centered, alpha, phi)
    _, g0, _ = hypergradient_closed_form(problem, alpha, phi)
    a, b, c = (jax.flatten_util.ravel_pytree(g)[0] for g in (g1, g2, g0))
    assert float(jnp.linalg.norm(a - b) / jnp.linalg.norm(a)) < 1e-5
    assert float(jnp.linalg.norm(a - c) / jnp.linalg.norm(c)) > 1e-2  # it is another signal
    # local: the meta gradient is the weights' VJP of -(2 eta / B^2) x first-order advantage
    _, g_local, inner = hypergradient_local(problem, alpha, phi)
    pi = problem.policy_apply(phi, obs)
    dq = jax.grad(lambda act: jnp.sum(problem.q_fn(obs, act)))(pi)
    first = jnp.sum((problem.batch.actions - pi) * dq, axis=-1)
    b_size = obs.shape[0]
    _, vjp = jax.vjp(problem.weight_fn, alpha)
    (by_hand,) = vjp(-(2 * problem.eta / b_size**2) * first)
    x, y = (jax.flatten_util.ravel_pytree(g)[0] for g in (g_local, by_hand))
    assert float(jnp.linalg.norm(x)) > 0
    assert float(jnp.linalg.norm(x - y) / jnp.linalg.norm(y)) < 1e-5
    assert np.allclose(inner.pred, pi, atol=1e-6)


@pytest.mark.parametrize("advantage_of", ["first-order", "exact", "value"])
def test_action_term_adds_the_rescaled_advantage(advantage_of: str) -> None:
    """``action_term=c``: dJ/dalpha gains the weights' VJP of ``-k A_i / (B q_scale)``, ``A``
    the first-order advantage ``(a - pi) . grad_a Q(s, pi)``, the exact one
    ``Q(s, a) - Q(s, pi)`` or IQL's ``Q(s, a) - V(s)``, and ``k`` such that the term's spread
    is ``c`` times that of the policy's values Q(s, pi(s + noise)) / (B q_scale), the
    weighted objective's direct term."""
    problem, alpha, phi = _hyper_problem(jax.random.PRNGKey(5), hidden=32, eta=1e-3)
    q_scale, scale = 2.0, 2.0
    problem = problem._replace(weighted_states=True, q_scale=jnp.asarray(q_scale))
    v = jnp.sin(problem.batch.observations[:, 0])  # any V(s): the term uses it as given
    if advantage_of == "value":
        with pytest.raises(VacoError, match="needs the critic's V"):
            with_action_term(hypergradient_autodiff, scale, "value")(problem, alpha, phi)
        problem = problem._replace(v=v)
    _, g0, _ = hypergradient_autodiff(problem, alpha, phi)
    combined = with_action_term(hypergradient_autodiff, scale, advantage_of)
    _, g2, inner = combined(problem, alpha, phi)
    obs, b = problem.batch.observations, problem.batch.observations.shape[0]
    pi = problem.policy_apply(phi, obs)
    if advantage_of == "exact":
        first = problem.q_fn(obs, problem.batch.actions) - problem.q_fn(obs, pi)
    elif advantage_of == "value":
        first = problem.q_fn(obs, problem.batch.actions) - v
    else:
        dq = jax.grad(lambda act: jnp.sum(problem.q_fn(obs, act)))(pi)
        first = jnp.sum((problem.batch.actions - pi) * dq, axis=-1)
    values = problem.q_fn(obs, problem.policy_apply(phi, problem.noisy_obs))
    term = -first / (b * q_scale)
    term = term * scale * (jnp.std(values) / (b * q_scale)) / jnp.std(term)
    _, vjp = jax.vjp(problem.weight_fn, alpha)
    (by_hand,) = vjp(term)
    x, y, base = (jax.flatten_util.ravel_pytree(g)[0] for g in (g2, by_hand, g0))
    assert float(jnp.linalg.norm(y)) > 0.1 * float(jnp.linalg.norm(base))
    assert float(jnp.linalg.norm(x - base - y) / jnp.linalg.norm(y)) < 1e-4
    assert np.allclose(inner.pred, pi, atol=1e-6)
    with pytest.raises(VacoError, match="action_term"):
        make_algorithm("vaco", 3, 2, {"action_term": -1.0})


def test_weighted_signal_is_the_weighted_outer_objectives_hypergradient() -> None:
    """`vaco.analysis.signal`'s ``weighted`` preference, scaled by eta / B, is -dJ/dw at
    uniform weights for J averaged over the weighted states (``outer_states="weighted"``)."""
    from vaco.analysis.signal import batch_signals

    problem, _, phi = _hyper_problem(jax.random.PRNGKey(4), hidden=16, eta=1e-2)
    obs, actions, eta = problem.batch.observations, problem.batch.actions, problem.eta
    q_scale = jnp.mean(jnp.abs(problem.q_fn(obs, actions))) + 1e-6

    def objective(w: jax.Array) -> jax.Array:
        phi_prime = virtual_step(problem.policy_apply, phi, problem.batch, w, eta)
        return -jnp.mean(w * problem.q_fn(obs, problem.policy_apply(phi_prime, obs))) / q_scale

    b = obs.shape[0]
    by_autodiff = -jax.grad(objective)(jnp.ones(b))
    signals = batch_signals(
        problem.policy_apply, problem.q_fn, lambda o: jnp.zeros(o.shape[0]), phi, obs, actions, eta
    )
    assert np.allclose(by_autodiff, eta / b * signals["weighted"], rtol=1e-4, atol=1e-7)
    assert not np.allclose(signals["weighted"], signals["raw"])


def test_hypergradient_matches_central_finite_differences() -> None:
    with jax.enable_x64(True):
        problem, alpha, phi = _hyper_problem(jax.random.PRNGKey(1), eta=0.05)

        def to64(tree: object) -> object:
            return jax.tree_util.tree_map(lambda x: jnp.asarray(x, jnp.float64), tree)

        batch = Batch(*to64(tuple(problem.batch)))  # type: ignore[misc]
        problem = problem._replace(batch=batch, noisy_obs=to64(problem.noisy_obs))
        alpha, phi = to64(alpha), to64(phi)
        _, grad, _ = hypergradient_closed_form(problem, alpha, phi)
        flat, unravel = jax.flatten_util.ravel_pytree(alpha)
        direction = jax.random.normal(jax.random.PRNGKey(2), flat.shape, jnp.float64)

        def objective(vec: jax.Array) -> jax.Array:
            phi_prime = virtual_step(
                problem.policy_apply, phi, batch, problem.weight_fn(unravel(vec)), problem.eta
            )
            return outer_objective(problem, phi_prime, problem.weight_fn(unravel(vec)))

        h = 1e-5
        fd = (objective(flat + h * direction) - objective(flat - h * direction)) / (2 * h)
        analytic = jnp.dot(jax.flatten_util.ravel_pytree(grad)[0], direction)
        assert abs(float(analytic)) > 1e-8
        assert float(fd) == pytest.approx(float(analytic), rel=1e-5)


def test_configs_and_overrides() -> None:
    # YAML 1.1 reads 1e-4 as a string: a float field takes it; nothing else is converted
    cfg = make_config("vaco", {"meta_lr": "1e-4", "normalize_weights": False, "meta_steps": 2})
    assert cfg.meta_lr == 1e-4 and cfg.normalize_weights is False  # type: ignore[attr-defined]
    assert make_config("bc", {"lr": 1}).lr == 1.0 and isinstance(
        make_config("bc", {"lr": 1}).lr, float
    )
    assert make_config("vaco-no-q").meta_use_q is False  # type: ignore[attr-defined]
    assert make_config("td3bc").normalize_states is True
    defaults = make_config("iql")
    assert (
        defaults.hidden,
        defaults.n_layers,
        defaults.lr,
        defaults.adam_eps,
        defaults.discount,
    ) == (256, 3, 3e-4, 1e-5, 0.99)
    with pytest.raises(VacoError, match="unknown option 'nope'"):
        make_config("vaco", {"nope": 1})
    for field, wrong in [("meta_lr", "fast"), ("normalize_weights", "false"), ("hidden", True)]:
        with pytest.raises(VacoError, match=f"option {field}=.* for vaco must be of type"):
            make_config("vaco", {field: wrong})
    with pytest.raises(VacoError, match="unknown meta_output 'huge'"):
        make_config("vaco", {"meta_output": "huge"})
    with pytest.raises(VacoError, match="unknown algorithm"):
        make_config("nope")
    with pytest.raises(VacoError, match="at least one input"):
        make_algorithm(
            "vaco", 3, 2, {"meta_use_state": False, "meta_use_action": False, "meta_use_q": False}
        )


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_every_update_is_pure_and_finite(name: str) -> None:
    algo = make_algorithm(name, 3, 2, {"hidden": 16, "batch_size": 8})
    state = algo.init(jax.random.PRNGKey(0))
    obs = jax.random.normal(jax.random.PRNGKey(1), (8, 3))
    batch = Batch(obs, jnp.tanh(obs[:, :2]), jnp.ones(8), obs, jnp.zeros(8))
    for phase in algo.phases(4):
        new, metrics = phase.update(state, batch, jax.random.PRNGKey(2))
        again, _ = phase.update(state, batch, jax.random.PRNGKey(2))
        assert all(np.isfinite(float(v)) for v in metrics.values()), metrics
        same = jax.tree_util.tree_map(lambda a, b: bool(jnp.array_equal(a, b)), new, again)
        assert all(jax.tree_util.tree_leaves(same))
        state = new
    action = algo.act(state, obs)
    assert action.shape == (8, 2) and float(jnp.max(jnp.abs(action))) <= 1.0


def test_iql_policy_dropout_trains_with_masks_and_acts_without() -> None:
    obs = jax.random.normal(jax.random.PRNGKey(1), (8, 3))
    batch = Batch(obs, jnp.tanh(obs[:, :2]), jnp.ones(8), obs, jnp.zeros(8))
    tiny = {"hidden": 16, "batch_size": 8}
    plain = make_algorithm("iql", 3, 2, tiny)
    dropped = make_algorithm("iql", 3, 2, {**tiny, "policy_dropout": 0.5})
    state = plain.init(jax.random.PRNGKey(0))
    # the same parameters either way: dropout has none
    assert jax.tree_util.tree_structure(state) == jax.tree_util.tree_structure(
        dropped.init(jax.random.PRNGKey(0))
    )
    base, _ = plain.update(state, batch, jax.random.PRNGKey(2))
    masked, _ = dropped.update(state, batch, jax.random.PRNGKey(2))
    other, _ = dropped.update(state, batch, jax.random.PRNGKey(3))
    again, _ = dropped.update(state, batch, jax.random.PRNGKey(2))
    assert _leaves_changed(base.policy.params, masked.policy.params)  # the masks act
    assert _leaves_changed(masked.policy.params, other.policy.params)  # drawn from the key
    assert not _leaves_changed(masked.policy.params, again.policy.params)
    assert not _leaves_changed(base.critic, masked.critic)  # only the policy has dropout
    # acting never drops: deterministic, and equal to the same network without dropout
    np.testing.assert_array_equal(dropped.act(masked, obs), dropped.act(masked, obs))
    np.testing.assert_array_equal(dropped.act(masked, obs), plain.act(masked, obs))
    with pytest.raises(VacoError, match="policy_dropout must be in"):
        make_algorithm("iql", 3, 2, {"policy_dropout": 1.0})
    with pytest.raises(VacoError, match="needs a key"):
        dropped.policy.weighted_step(state.policy, batch, jnp.ones(8))


def _leaves_changed(before: object, after: object) -> bool:
    diff = jax.tree_util.tree_map(lambda a, b: not bool(jnp.array_equal(a, b)), before, after)
    return any(jax.tree_util.tree_leaves(diff))


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_every_phase_learns_on_a_repeated_batch(name: str) -> None:
    """A no-op update would pass the purity test; here each phase must move the networks it
    trains and lower its own loss on one batch seen 40 times."""
    algo = make_algorithm(name, 3, 2, {"hidden": 16, "batch_size": 8})
    state = algo.init(jax.random.PRNGKey(0))
    obs = jax.random.normal(jax.random.PRNGKey(1), (8, 3))
    batch = Batch(obs, jnp.tanh(obs[:, :2]), obs[:, 2], obs, jnp.zeros(8))
    for phase in algo.phases(40):
        update = jax.jit(phase.update)
        start = state
        losses = []
        for i in range(40):
            state, metrics = update(state, batch, jax.random.PRNGKey(i))
            names = ("bc_loss", "td_loss", "critic_loss", "weighted_bc_loss")
            loss = next(k for k in names if k in metrics)
            losses.append(float(metrics[loss]))
        assert np.mean(losses[-5:]) < 0.9 * np.mean(losses[:5]), (phase.name, loss, losses)
        # policy phases move the policy (and VACO's meta network); value phases and the
        # single-phase critics' algorithms move the critic
        if phase.evaluates:
            assert _leaves_changed(start.policy.params, state.policy.params), phase.name
        if hasattr(state, "meta") and phase.evaluates:
            assert _leaves_changed(start.meta.params, state.meta.params), phase.name
        if hasattr(state, "critic") and (not phase.evaluates or phase.name in ("train", "joint")):
            assert _leaves_changed(start.critic, state.critic), phase.name


def test_virtual_step_and_outer_objective_by_hand() -> None:
    """A linear policy ``pi(s) = s w`` on two samples, worked out on paper.

    pred = (0.5, 1.0), residual = pred - a = (0.5, 0.0), weights (1, 3):
    J_BC^w = (1 * 0.25 + 3 * 0) / 2 = 0.125; dJ/dw = (2 / 2) * (1 * 1 * 0.5 + 3 * 2 * 0) = 0.5;
    w' = 0.5 - 0.1 * 0.5 = 0.45. Outer: actions (0.45, 0.9) on Q(s, a) = -(a - 1)^2, so
    Q = (-0.3025, -0.01), mean -0.15625, and J = 0.15625 / q_scale (0.5) = 0.3125.
    """
    obs = jnp.array([[1.0], [2.0]])
    batch = Batch(obs, jnp.array([[0.0], [1.0]]), jnp.zeros(2), obs, jnp.zeros(2))

    def policy_apply(params: dict[str, jax.Array], s: jax.Array) -> jax.Array:
        return s @ params["w"]

    weights = jnp.array([1.0, 3.0])
    phi = {"w": jnp.array([[0.5]])}
    assert float(weighted_bc_loss(policy_apply(phi, obs), batch.actions, weights)) == 0.125
    phi_prime = virtual_step(policy_apply, phi, batch, weights, 0.1)
    assert float(phi_prime["w"][0, 0]) == pytest.approx(0.45, abs=1e-7)

    def q_fn(s: jax.Array, a: jax.Array) -> jax.Array:
        return -((a[:, 0] - 1.0) ** 2)

    problem = OuterProblem(
        lambda alpha: weights, policy_apply, q_fn, batch, obs, jnp.asarray(0.5), 0.1
    )
    assert float(outer_objective(problem, phi_prime, weights)) == pytest.approx(0.3125, abs=1e-6)
    weighted = problem._replace(weighted_states=True)
    # over the weighted states: mean(-w * Q) = (0.3025 + 3 * 0.01) / 2 = 0.16625, / 0.5
    assert float(outer_objective(weighted, phi_prime, weights)) == pytest.approx(0.3325, abs=1e-6)


def test_bounded_meta_output_and_meta_step_counts() -> None:
    x = 10.0 * jax.random.normal(jax.random.PRNGKey(0), (64, 5))
    meta = MetaScorer((16, 16), "bounded", 20.0)
    w = meta.apply(meta.init(jax.random.PRNGKey(1), x), x)
    assert float(jnp.min(w)) >= 20.0**-0.5 - 1e-6 and float(jnp.max(w)) <= 20.0**0.5 + 1e-6
    # centred logits: a shift of the output bias common to the batch changes no weight
    centered = MetaScorer((16, 16), "bounded", 20.0, center=True)
    params = centered.init(jax.random.PRNGKey(1), x)
    shifted = jax.tree_util.tree_map_with_path(
        lambda path, p: p + 3.0 if "Dense_2" in str(path) and "bias" in str(path) else p, params
    )
    a, b = centered.apply(params, x), centered.apply(shifted, x)
    assert np.allclose(a, b, atol=1e-5) and not np.allclose(a, meta.apply(shifted, x))
    # centred on the median: the two middle weights of the batch multiply to 1, the
    # window's middle, where the mean-centred ones need not
    by_median = MetaScorer((16, 16), "bounded", 20.0, center=True, center_by="median")
    middle = np.sort(np.asarray(by_median.apply(params, x)))[31:33]
    assert float(np.prod(middle)) == pytest.approx(1.0, abs=1e-5)
    assert float(np.prod(np.sort(np.asarray(a))[31:33])) != pytest.approx(1.0, abs=1e-3)
    with pytest.raises(VacoError, match="meta_center_logits=true"):
        make_algorithm("vaco", 3, 2, {"hidden": 16, "meta_center_by": "median"})

    obs = jax.random.normal(jax.random.PRNGKey(1), (8, 3))
    batch = Batch(obs, jnp.tanh(obs[:, :2]), jnp.ones(8), obs, jnp.zeros(8))

    def meta_after(options: dict[str, str], steps: int) -> list[jax.Array]:
        algo = make_algorithm("vaco", 3, 2, {"hidden": 16, "batch_size": 8, **options})
        state = algo.init(jax.random.PRNGKey(0))
        bilevel = algo.phases(steps)[1]
        history = [state.meta.params]
        for _ in range(steps):
            state, _ = bilevel.update(state, batch, jax.random.PRNGKey(2))
            history.append(state.meta.params)
        return history

    def same(a: object, b: object) -> bool:
        return all(jax.tree_util.tree_leaves(jax.tree_util.tree_map(jnp.array_equal, a, b)))

    every = meta_after({"meta_every": 2}, 3)
    assert not same(every[0], every[1])  # step 0 updates the meta network
    assert same(every[1], every[2])  # step 1 does not
    assert not same(every[2], every[3])
    once, twice = meta_after({}, 1), meta_after({"meta_steps": 2}, 1)
    assert not same(once[1], twice[1])


def test_awr_prior_starts_at_iqls_weights_and_learns_a_bounded_correction() -> None:
    options = {"hidden": 16, "batch_size": 8, "meta_prior": "awr", "weight_ratio": 4.0}
    algo = make_algorithm("vaco", 3, 2, options)
    state = algo.init(jax.random.PRNGKey(0))
    k1, k2 = jax.random.split(jax.random.PRNGKey(1))
    obs, act = jax.random.normal(k1, (8, 3)), jnp.tanh(jax.random.normal(k2, (8, 2)))
    batch = Batch(obs, act, jnp.ones(8), obs, jnp.zeros(8))
    q = algo.q_fn(state.critic.q.params)(obs, act)
    prior = awr_weights(q - algo.state_value(state, batch), 3.0, 100.0)
    assert float(jnp.std(prior)) > 0.0  # a random critic's advantages differ
    # the output layer starts at zero: the first weights are IQL's, scaled to mean 1
    assert np.allclose(algo.weights_for(state, batch), prior / jnp.mean(prior), rtol=1e-5)
    bilevel = algo.phases(4)[1]
    for _ in range(4):
        state, _ = bilevel.update(state, batch, jax.random.PRNGKey(2))
    factor = np.asarray(algo.weights_for(state, batch) / prior)
    assert factor.max() > factor.min() * (1 + 1e-4)  # the hypergradient moved the correction
    assert factor.max() / factor.min() <= 4.0 + 1e-4  # within the window
    with pytest.raises(VacoError, match="meta_output=bounded"):
        make_algorithm("vaco", 3, 2, {**options, "meta_output": "softplus"})


@pytest.mark.parametrize("name", ["bc", "iql", "vaco", "bc-awr"])
def test_cosine_policy_lr_falls_to_zero_over_the_policy_phase(name: str) -> None:
    """policy_lr_schedule=cosine: the first policy step equals the constant rate's, the step
    half-way is half as long, and after the phase's last step the policy no longer moves."""
    from vaco.algos.bc import cosine_factor

    factors = [float(cosine_factor(jnp.asarray(t), 8)) for t in (0, 4, 8, 12)]
    np.testing.assert_allclose(factors, [1, 0.5, 0, 0], atol=1e-6)
    tiny = {"hidden": 16, "batch_size": 8}
    constant = make_algorithm(name, 3, 2, tiny)
    cosine = make_algorithm(name, 3, 2, {**tiny, "policy_lr_schedule": "cosine"})
    obs = jax.random.normal(jax.random.PRNGKey(1), (8, 3))
    batch = Batch(obs, jnp.tanh(obs[:, :2]), obs[:, 2], obs, jnp.zeros(8))
    key = jax.random.PRNGKey(2)
    total = 8
    policy_update = jax.jit([p for p in cosine.phases(total) if p.evaluates][-1].update)
    plain_update = jax.jit([p for p in constant.phases(total) if p.evaluates][-1].update)
    state = cosine.init(jax.random.PRNGKey(0))

    def step(params: object, after: object) -> float:
        moved = jax.tree_util.tree_map(lambda a, b: jnp.sum((a - b) ** 2), params, after)
        return float(sum(jax.tree_util.tree_leaves(moved))) ** 0.5

    first, _ = policy_update(state, batch, key)
    plain, _ = plain_update(state, batch, key)
    for a, b in zip(
        jax.tree_util.tree_leaves(first.policy.params),
        jax.tree_util.tree_leaves(plain.policy.params),
        strict=True,
    ):
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-9)
    lengths = []
    for _ in range(total + 1):
        after, _ = policy_update(state, batch, key)
        lengths.append(step(state.policy.params, after.policy.params))
        state = after
    assert lengths[0] > 0 and lengths[total] == 0.0, lengths
    assert lengths[total // 2] < 0.75 * lengths[0], lengths

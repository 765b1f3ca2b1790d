"""Every algorithm's typed config, in one JAX-free module: the fields, their defaults (the
paper's Table 7 where it gives them) and each field's help text, which is what
``vaco train ALGO --help`` prints. Importing it loads no numerical stack, so the command line
parses and answers ``--help`` at once.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any, Literal

from vaco.config import RewardMode
from vaco.errors import VacoError


def doc(text: str, default: Any) -> Any:
    """A dataclass field with a help text (shown by ``vaco train ALGO --help``)."""
    return field(default=default, metadata={"help": text})


def literal_choices(hint: Any) -> tuple[Any, ...] | None:
    """The allowed values of a ``Literal[...]`` type hint, else None."""
    return typing.get_args(hint) if typing.get_origin(hint) is Literal else None


@dataclass(frozen=True)
class CommonConfig:
    """Fields every algorithm has; defaults are the paper's Table 7."""

    batch_size: int = doc("minibatch size", 256)
    hidden: int = doc("hidden units per layer", 256)
    n_layers: int = doc("linear layers per network (3: two hidden layers and the output)", 3)
    discount: float = doc("discount factor gamma", 0.99)
    lr: float = doc("learning rate of value, critic and policy networks", 3e-4)
    adam_eps: float = doc("Adam epsilon", 1e-5)
    weight_decay: float = doc("L2 weight decay added to gradients (PyTorch Adam semantics)", 1e-6)
    tau: float = doc("Polyak rate of target networks", 0.005)
    normalize_states: bool = doc(
        "standardise states with dataset mean/std (TD3+BC's default; on locomotion data every "
        "algorithm's, a domain default)",
        False,
    )
    reward_mode: RewardMode = doc(
        "reward convention: auto, none, locomotion (IQL) or antmaze (r - 1)", "auto"
    )
    pixel_features: int = doc("pixels only: features of the encoder's output (DrQ's 50)", 50)
    pixel_filters: int = doc("pixels only: filters of each 3x3 convolution (DrQ's 32)", 32)
    pixel_shift: int = doc("pixels only: random-shift augmentation, in pixels (DrQ's 4)", 4)

    def __post_init__(self) -> None:
        """Refuse values outside a field's ``Literal`` choices, and sizes below 1."""
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            choices = literal_choices(hints[f.name])
            if choices is not None and value not in choices:
                raise VacoError(f"unknown {f.name} '{value}'; use {', '.join(map(str, choices))}")
        for name in ("batch_size", "hidden", "n_layers", "pixel_features", "pixel_filters"):
            if getattr(self, name) < 1:
                raise VacoError(f"{name} must be at least 1 (got {getattr(self, name)})")


@dataclass(frozen=True)
class PolicyConfig(CommonConfig):
    """Fields of the BC-style policy (`vaco.algos.bc.PolicyPart`) that BC, IQL, VACO and the
    weighted BC baselines share."""

    policy_lr_schedule: Literal["constant", "cosine"] = doc(
        "the policy's learning rate over its training phase: constant, or cosine to 0 (the "
        "actor schedule of the official IQL code, on which the paper built VACO, and of CORL's "
        "IQL)",
        "constant",
    )


@dataclass(frozen=True)
class BCConfig(PolicyConfig):
    """Behaviour cloning, Eq. 4: ``min_phi mean ||pi_phi(s) - a||^2``."""


@dataclass(frozen=True)
class TD3Config(CommonConfig):
    """Offline TD3: no behaviour term."""

    policy_noise: float = doc("std of target policy smoothing noise", 0.2)
    noise_clip: float = doc("clip of target policy smoothing noise", 0.5)
    policy_delay: int = doc("critic updates per actor update", 2)
    reward_mode: RewardMode = doc("reward convention (TD3+BC uses raw rewards)", "none")


@dataclass(frozen=True)
class TD3BCConfig(TD3Config):
    """TD3+BC: TD3 plus a BC term, states normalised."""

    alpha: float = doc("balance of the Q term against BC", 2.5)
    normalize_states: bool = doc("standardise states with dataset mean/std", True)


@dataclass(frozen=True)
class ValueConfig(PolicyConfig):
    """Fields of IQL's value learning."""

    expectile: float = doc("expectile tau of the V regression (0.9 is IQL's AntMaze choice)", 0.7)


@dataclass(frozen=True)
class IQLConfig(ValueConfig):
    """IQL: expectile V, TD Q on V(s'), AWR policy extraction."""

    beta: float = doc("inverse temperature of the advantage weights", 3.0)
    max_weight: float = doc("clip of the advantage weights", 100.0)
    policy_dropout: float = doc(
        "dropout after each hidden layer of the policy, in training only (IQL's 0.1 on "
        "Kitchen and Adroit, the domains' default); 0 turns it off",
        0.0,
    )


@dataclass(frozen=True)
class CQLConfig(CommonConfig):
    """CQL(H) on SAC, the CQL paper's Gym locomotion settings."""

    n_layers: int = doc("linear layers per network (4: three hidden layers, as CQL's code)", 4)
    alpha_cql: float = doc("weight of the conservative penalty (the paper's min_q_weight)", 5.0)
    n_actions: int = doc("uniform and policy actions sampled per state for the penalty", 10)
    temperature: float = doc("temperature of the penalty's logsumexp", 1.0)
    policy_lr: float = doc("learning rate of the actor and the entropy temperature", 1e-4)
    init_alpha: float = doc("initial SAC entropy temperature", 1.0)
    reward_mode: RewardMode = doc("reward convention (CQL uses raw rewards)", "none")
    adam_eps: float = doc("Adam epsilon", 1e-8)
    weight_decay: float = doc("L2 weight decay added to gradients", 0.0)


@dataclass(frozen=True)
class VACOConfig(ValueConfig):
    """VACO. Defaults are Table 7's where the paper gives them; the choices the paper leaves
    open are marked, with the reason (evidence in benchmarks/results/vaco-design.md).
    """

    meta_lr: float = doc("learning rate of the meta-scoring network (Table 7)", 3e-5)
    meta_adam_eps: float = doc(
        "Adam epsilon of the meta network. Not Table 7's 1e-5: the one-step hypergradient "
        "scales with eta and its per-parameter RMS sits far below 1e-5, where Adam's eps "
        "would swallow it; 1e-12 keeps Adam's step scale-free",
        1e-12,
    )
    virtual_lr: float = doc(
        "eta, the size of the differentiable inner step (open in the paper): the policy's own "
        "learning rate, so phi' stays in the one-step regime the approximation assumes",
        3e-4,
    )
    noise_max: float = doc(
        "sigma at the start of the bi-level phase, in units of each state dimension's batch "
        "std (the paper's 1 -> 0; its units are open)",
        1.0,
    )
    noise_schedule: Literal["linear", "cosine", "constant"] = doc(
        "how sigma falls to 0: linear (paper), cosine or constant", "linear"
    )
    outer_q_normalize: bool = doc(
        "divide J_pi by mean|Q| of the batch (no gradient), as TD3+BC's lambda does, so the "
        "hypergradient's scale does not depend on the reward units",
        True,
    )
    normalize_weights: bool = doc(
        "divide weights by their batch mean so J_BC^w keeps BC's scale and the trivial "
        "all-zero solution (Section 4.3) cannot occur",
        True,
    )
    meta_output: Literal["bounded", "softplus"] = doc(
        "the meta network's output (open in the paper): bounded keeps any two weights within "
        "a factor weight_ratio of each other, an effective-sample-size floor by construction; "
        "softplus is unbounded, and on hopper-medium-expert it collapsed onto 3% of the batch "
        "and the policy with it (benchmarks/results/vaco-design.md)",
        "bounded",
    )
    weight_ratio: float = doc("largest ratio between two weights when meta_output=bounded", 20.0)
    meta_center_logits: bool = doc(
        "subtract the batch mean of the meta network's logits before its output: a shift "
        "common to the batch changes no normalised weight, so Adam's sign-like steps (eps "
        "1e-12) let it drift until every logit sits in the bound's flat end and the weights "
        "are uniform (measured with meta_signal=local on hopper-medium-expert)",
        False,
    )
    meta_center_by: Literal["mean", "median"] = doc(
        "what meta_center_logits subtracts: the batch mean of the logits, or their median, "
        "so that the bound's window runs from the median weight / sqrt(weight_ratio) to "
        "the median weight * sqrt(weight_ratio), where bc-state-adv clips its exponent. "
        "Tried because with the mean walker2d-medium-replay's largest final weights reached "
        "10-56 times the batch mean, the clipped member's 6-9; in two grid cells the median "
        "changed the weights hardly at all and capped neither (benchmarks/results/vaco-design.md)",
        "mean",
    )
    meta_q_input: Literal["standardized", "scaled", "raw"] = doc(
        "how Q enters the meta network: standardized over the batch ((Q - mean) / std), "
        "scaled (Q / mean|Q|, which keeps its sign) or raw (the critic's units, as Eq. 5 "
        "writes it; with large Q it dominates the other inputs)",
        "standardized",
    )
    meta_use_state: bool = doc("feed the state to the meta network (ablation: False)", True)
    meta_use_action: bool = doc("feed the action to the meta network", True)
    meta_use_q: bool = doc("feed Q(s, a) to the meta network (ablation: False)", True)
    hypergradient: Literal["autodiff", "closed-form", "auto"] = doc(
        "autodiff (through the unrolled inner step), closed-form (one JVP and one VJP), or auto "
        "(a run times both on its data first and keeps the faster; vaco/loop/tuning.py). The forms "
        "agree to float32 precision; over 5 interleaved passes on a 2-core CPU neither was "
        "always faster (benchmarks/hypergradient.py). autodiff is the default because a fixed "
        "form keeps fresh runs bit-identical",
        "autodiff",
    )
    meta_every: int = doc(
        "update the meta network on every k-th bi-level step only (fewer meta steps per "
        "policy step)",
        1,
    )
    meta_steps: int = doc(
        "meta updates per bi-level step, each a new hypergradient on the same batch at the "
        "same policy (more meta steps per policy step)",
        1,
    )
    meta_signal: Literal["paper", "centered", "local"] = doc(
        "the per-sample signal the meta network learns from. paper: Eq. 8's one-step "
        "hypergradient, dJ/dw_i = -(eta/B) <grad J(phi'), grad l_i(phi)>. centered: the same "
        "with the outer objective's action gradient centred by its batch mean, which removes "
        "the tilt every sample shares through the policy's tangent kernel. local: each "
        "sample's own term with an identity kernel, dJ/dw_i proportional to "
        "-(a_i - pi(s_i)) . grad_a Q(s_i, pi(s_i)), the first-order advantage of the sample's "
        "action over the policy's (benchmarks/signal_study.py, vaco-design.md)",
        "paper",
    )
    outer_states: Literal["data", "weighted"] = doc(
        "the states the outer objective J_pi averages over. data: the batch as sampled, Eq. 6 "
        "as the paper writes it. weighted: the batch under the meta weights, J = mean(-w * "
        "Q(s, pi_phi'(s))), standing in for the imitator's own state distribution (a policy "
        "that clones the weighted data visits the weighted data's states), so dJ/dw_i also "
        "holds the value of the sample's state under the policy. Action-only signals are near "
        "zero where medium and expert states do not overlap (signal_study.py, vaco-design.md). "
        "Locomotion datasets default to weighted (vaco/data/domains.py); vaco-paper keeps data",
        "data",
    )
    action_term: float = doc(
        "add to the meta network's signal each sample's first-order advantage over the "
        "policy's action, -(a_i - pi(s_i)) . grad_a Q(s_i, pi(s_i)) (meta_signal=local's term), "
        "rescaled per batch so its std is this multiple of the std of the policy's value "
        "Q(s, pi(s)) over the batch, the scale of outer_states=weighted's direct term. The "
        "one-step hypergradient weighs that action term by eta, which leaves it orders below "
        "the direct state term; 0 (the paper's path) adds nothing. The projectile toy "
        "defaults to 1, a domain default (vaco/data/domains.py, vaco-design.md)",
        0.0,
    )
    meta_entropy: float = doc(
        "tau: add tau * s * mean(w log w), KL(weights || uniform) at mean-1 weights, to the "
        "outer objective, s the spread std(Q(s, pi(s + noise))) / q_scale of its state term. "
        "J is linear in the weights, so without it Adam drives every logit into the bound's "
        "flat ends and the weights become a threshold of the signal (walker2d-medium-replay: "
        "median 0.22, 90th percentile 4.2, largest 5.4); with it J's optimum is w "
        "proportional to exp(signal / (tau s)). At tau 1 the weights graded and VACO scored at "
        "BC's level there (vaco-design.md). 0: none",
        0.0,
    )
    action_advantage: Literal["first-order", "exact", "value"] = doc(
        "the advantage action_term adds: first-order, (a_i - pi(s_i)) . grad_a Q(s_i, pi(s_i)) "
        "(what the one-step hypergradient sees with an identity kernel), exact, "
        "Q(s_i, a_i) - Q(s_i, pi(s_i)) (what the policy gains by moving all the way to a_i, "
        "as weighted BC's many steps do; the linearisation misjudges actions far from pi), or "
        "value, Q(s_i, a_i) - V(s_i) with the frozen critic's V, IQL's advantage (over the "
        "data's upper-expectile action, not the policy's; no longer the hypergradient's term)",
        "first-order",
    )
    state_term: Literal["policy", "critic"] = doc(
        "the state's value in outer_states=weighted's direct term dJ/dw_i, and the spread "
        "action_term and meta_entropy are scaled by: policy, Q(s_i, pi_phi'(s_i + noise)) as "
        "the weighted J writes it, a value that moves with the policy being learned; critic, "
        "the frozen critic's V(s_i), the state term bc-state-adv applies (J's value and its "
        "gradient through phi' unchanged; vaco-design.md)",
        "policy",
    )
    meta_use_advantage: bool = doc(
        "also feed the meta network Q(s, a) - V(s), IQL's advantage from the frozen critic, "
        "standardised over the batch like Q",
        False,
    )
    meta_use_policy_advantage: bool = doc(
        "also feed the meta network Q(s, a) - Q(s, pi(s)), the frozen critic's advantage of the "
        "sample's action over the current policy's, standardised over the batch: "
        "action_advantage=exact's term as an input, so a network whose signal orders the "
        "actions at a state need not learn Q(s, pi(s)) from the state first "
        "(vaco-design.md)",
        False,
    )
    meta_prior: Literal["none", "awr"] = doc(
        "none: the weights are the meta network's output (the paper). awr: the meta network's "
        "bounded output multiplies IQL's advantage weights min(exp(meta_prior_beta (Q - V)), "
        "meta_prior_max) from the frozen critic (no gradient), its output layer starting at "
        "zero, so the bi-level phase starts from IQL's weights and learns a correction within "
        "a factor sqrt(weight_ratio) either way: IQL's weights on VACO's own critic (bc-awr) "
        "scored 6.5 points above the best learned VACO weights on walker2d-medium-expert. "
        "Locomotion's default (vaco/data/domains.py, vaco-design.md)",
        "none",
    )
    meta_prior_beta: float = doc("meta_prior=awr: the inverse temperature beta (IQL's)", 3.0)
    meta_prior_max: float = doc("meta_prior=awr: the clip of exp(beta (Q - V)) (IQL's)", 100.0)
    schedule: Literal["two-phase", "joint"] = doc(
        "two-phase (Algorithm 1) or joint (Algorithm 2)", "two-phase"
    )
    value_steps: int = doc("value-phase steps K1 of Algorithm 1; 0 means as many as K2", 0)


@dataclass(frozen=True)
class WeightedBCConfig(ValueConfig):
    """BC weighted by a fixed heuristic of a frozen IQL critic."""

    weighting: Literal["value", "awr", "state-advantage"] = doc(
        "heuristic: value (Q / mean|Q|), awr (exp(beta * A)) or state-advantage "
        "(exp(state_scale z(V) + advantage_scale z(A)) over the batch)",
        "awr",
    )
    beta: float = doc("inverse temperature of AWR weights", 3.0)
    max_weight: float = doc("clip of the AWR and value weights", 100.0)
    weight_ratio: float = doc(
        "largest ratio between two weights, as VACO's bounded meta output: for awr a floor "
        "of max_weight / weight_ratio, for state-advantage a clip of the exponent to the "
        "batch median -+ log(weight_ratio) / 2 (0: no bound)",
        0.0,
    )
    state_scale: float = doc("state-advantage: the weight of z(V(s)) in the exponent", 2.0)
    advantage_scale: float = doc("state-advantage: the weight of z(Q - V) in the exponent", 1.0)
    value_steps: int = doc("value-phase steps K1; 0 means as many as the policy steps", 0)

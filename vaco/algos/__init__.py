"""Every algorithm by name: where its implementation lives, its typed config and the preset
that makes a variant (``vaco-no-q`` is VACO with ``meta_use_q=False``).

This module and `vaco.algos.configs` import no JAX: the command line builds one subcommand
per name from them (``vaco train vaco-no-q --meta-lr 1e-4``) and answers ``--help`` without
loading the numerical stack. `make_algorithm` imports the implementation when a run builds it.

``make_config("vaco", {"meta_lr": 1e-4})`` is the typed config that a YAML file's or a
sweep's ``options:`` describe; a wrong field name or type is a one-line error that names it.
"""

from __future__ import annotations

import dataclasses
import importlib
import typing
from typing import TYPE_CHECKING, Any, NamedTuple

from vaco.algos.configs import (
    BCConfig,
    CommonConfig,
    CQLConfig,
    IQLConfig,
    TD3BCConfig,
    TD3Config,
    VACOConfig,
    WeightedBCConfig,
)
from vaco.errors import VacoError

if TYPE_CHECKING:
    from vaco.algos.base import Algorithm


class Spec(NamedTuple):
    entry: str
    """``module:Class`` of the implementation."""
    config_cls: type[CommonConfig]
    preset: dict[str, Any]
    summary: str

    @property
    def cls(self) -> type:
        """The implementation's class (imports it, and so JAX)."""
        module, name = self.entry.split(":")
        cls: type = getattr(importlib.import_module(module), name)
        return cls

    def default(self) -> CommonConfig:
        """The config this name trains with when nothing is overridden."""
        return self.config_cls(**self.preset)


ALGORITHMS: dict[str, Spec] = {
    "bc": Spec("vaco.algos.bc:BC", BCConfig, {}, "behaviour cloning (Eq. 4)"),
    "td3": Spec("vaco.algos.td3:TD3", TD3Config, {}, "offline TD3, no behaviour term"),
    "td3bc": Spec("vaco.algos.td3:TD3BC", TD3BCConfig, {}, "TD3+BC (alpha 2.5)"),
    "iql": Spec("vaco.algos.iql:IQL", IQLConfig, {}, "IQL with AWR policy extraction"),
    "cql": Spec(
        "vaco.algos.cql:CQL", CQLConfig, {}, "CQL(H) on SAC, the CQL paper's locomotion settings"
    ),
    "bc-value": Spec(
        "vaco.algos.weighted:WeightedBC",
        WeightedBCConfig,
        {"weighting": "value"},
        "BC weighted by Q / mean|Q|, frozen IQL critic",
    ),
    "bc-awr": Spec(
        "vaco.algos.weighted:WeightedBC",
        WeightedBCConfig,
        {"weighting": "awr"},
        "BC weighted by AWR, frozen IQL critic",
    ),
    "bc-state-adv": Spec(
        "vaco.algos.weighted:WeightedBC",
        WeightedBCConfig,
        {"weighting": "state-advantage", "weight_ratio": 20.0},
        "BC weighted by exp(2 z(V) + z(Q - V)) within a ratio 20, frozen IQL critic",
    ),
    "vaco": Spec(
        "vaco.algos.vaco:VACO", VACOConfig, {}, "VACO, Algorithm 1 (value phase, then bi-level)"
    ),
    "vaco-paper": Spec(
        "vaco.algos.vaco:VACO",
        VACOConfig,
        {
            "outer_states": "data",
            "action_term": 0.0,
            "policy_lr_schedule": "constant",
            "meta_prior": "none",
            "meta_use_advantage": False,
        },
        "VACO with Eq. 6 and 8 as the paper writes them (outer objective over the data's "
        "states, no added action term, a constant learning rate, weights from the meta "
        "network alone)",
    ),
    "vaco-alg2": Spec(
        "vaco.algos.vaco:VACO", VACOConfig, {"schedule": "joint"}, "VACO, Algorithm 2 (joint)"
    ),
    "vaco-no-q": Spec(
        "vaco.algos.vaco:VACO", VACOConfig, {"meta_use_q": False}, "ablation: meta input without Q"
    ),
    "vaco-no-state": Spec(
        "vaco.algos.vaco:VACO",
        VACOConfig,
        {"meta_use_state": False},
        "ablation: meta input without the state",
    ),
    "vaco-no-noise": Spec(
        "vaco.algos.vaco:VACO", VACOConfig, {"noise_max": 0.0}, "ablation: no outer-loop noise"
    ),
}


def spec_of(name: str) -> Spec:
    if name not in ALGORITHMS:
        raise VacoError(f"unknown algorithm '{name}'; choose one of {', '.join(ALGORITHMS)}")
    return ALGORITHMS[name]


def field_names(name: str) -> set[str]:
    """The config fields algorithm ``name`` has."""
    return {f.name for f in dataclasses.fields(spec_of(name).config_cls)}


def _typed(algo: str, name: str, hint: Any, value: Any) -> Any:
    """``value`` if it has the field's type; ints are floats too, and a float written as
    ``1e-4`` (which YAML 1.1 reads as a string) is read as one."""
    if hint is float and isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    if hint is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    base = hint if isinstance(hint, type) else str  # a Literal's choices: the config checks
    wrong = not isinstance(value, base) or (base is int and isinstance(value, bool))
    if wrong:
        shown = getattr(hint, "__name__", "str")
        raise VacoError(f"option {name}={value!r} for {algo} must be of type {shown}")
    return value


def make_config(name: str, overrides: dict[str, Any] | None = None) -> CommonConfig:
    """The config of algorithm ``name`` with its preset and ``overrides`` applied."""
    spec = spec_of(name)
    hints = typing.get_type_hints(spec.config_cls)
    values = dict(spec.preset)
    for key, value in (overrides or {}).items():
        if key not in hints:
            raise VacoError(
                f"unknown option '{key}' for {name}; its fields are listed by "
                f"`vaco train {name} --help`"
            )
        values[key] = _typed(name, key, hints[key], value)
    return spec.config_cls(**values)


def overrides_of(name: str, config: CommonConfig) -> dict[str, Any]:
    """The fields of ``config`` that differ from algorithm ``name``'s own config."""
    default = spec_of(name).default()
    return {
        f.name: getattr(config, f.name)
        for f in dataclasses.fields(config)
        if getattr(config, f.name) != getattr(default, f.name)
    }


def make_algorithm(
    name: str, obs_dim: int, act_dim: int, overrides: dict[str, Any] | None = None
) -> Algorithm[Any]:
    config = make_config(name, overrides)
    algo: Algorithm[Any] = spec_of(name).cls(config, obs_dim, act_dim)
    return algo


__all__ = ["ALGORITHMS", "Spec", "make_algorithm", "make_config", "overrides_of", "spec_of"]

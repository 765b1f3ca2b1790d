"""Every algorithm by name: its class, its typed config and the preset that makes a variant.

``make_algorithm("vaco-no-q", obs_dim, act_dim, {"meta_lr": 1e-4})`` builds VACO with the
Q input ablated and one field overridden.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from vaco.algos.base import Algorithm, CommonConfig, Phase, config_fields
from vaco.algos.bc import BC, BCConfig
from vaco.algos.cql import CQL, CQLConfig
from vaco.algos.iql import IQL, IQLConfig
from vaco.algos.td3 import TD3, TD3BC, TD3BCConfig, TD3Config
from vaco.algos.vaco import VACO, VACOConfig
from vaco.algos.weighted import WeightedBC, WeightedBCConfig
from vaco.errors import VacoError


class Spec(NamedTuple):
    cls: type
    config_cls: type
    preset: dict[str, Any]
    summary: str


ALGORITHMS: dict[str, Spec] = {
    "bc": Spec(BC, BCConfig, {}, "behaviour cloning (Eq. 4)"),
    "td3": Spec(TD3, TD3Config, {}, "offline TD3, no behaviour term"),
    "td3bc": Spec(TD3BC, TD3BCConfig, {}, "TD3+BC (alpha 2.5)"),
    "iql": Spec(IQL, IQLConfig, {}, "IQL with AWR policy extraction"),
    "cql": Spec(CQL, CQLConfig, {}, "CQL(H) on SAC, the CQL paper's locomotion settings"),
    "bc-value": Spec(
        WeightedBC,
        WeightedBCConfig,
        {"weighting": "value"},
        "BC weighted by Q / mean|Q|, frozen IQL critic",
    ),
    "bc-awr": Spec(
        WeightedBC, WeightedBCConfig, {"weighting": "awr"}, "BC weighted by AWR, frozen IQL critic"
    ),
    "vaco": Spec(VACO, VACOConfig, {}, "VACO, Algorithm 1 (value phase, then bi-level)"),
    "vaco-alg2": Spec(VACO, VACOConfig, {"schedule": "joint"}, "VACO, Algorithm 2 (joint updates)"),
    "vaco-no-q": Spec(VACO, VACOConfig, {"meta_use_q": False}, "ablation: meta input without Q"),
    "vaco-no-state": Spec(
        VACO, VACOConfig, {"meta_use_state": False}, "ablation: meta input without the state"
    ),
    "vaco-no-noise": Spec(VACO, VACOConfig, {"noise_max": 0.0}, "ablation: no outer-loop noise"),
}


def _parse_value(name: str, hint: Any, raw: Any) -> Any:
    """A ``--set`` or YAML value as the field's type (strings from the command line)."""
    if hint is float and isinstance(raw, int) and not isinstance(raw, bool):
        return float(raw)
    if not isinstance(raw, str) or hint not in (bool, int, float):
        return raw
    try:
        if hint is bool:
            low = raw.lower()
            if low not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError(raw)
            return low in ("true", "1", "yes")
        return hint(raw)
    except ValueError as exc:
        raise VacoError(f"option {name}={raw!r} is not a valid {hint.__name__}") from exc


def make_config(name: str, overrides: dict[str, Any] | None = None) -> CommonConfig:
    """The config of algorithm ``name`` with its preset and ``overrides`` applied."""
    if name not in ALGORITHMS:
        raise VacoError(f"unknown algorithm '{name}'; choose one of {', '.join(ALGORITHMS)}")
    spec = ALGORITHMS[name]
    fields = {f[0]: f[1] for f in config_fields(spec.config_cls)}
    values = dict(spec.preset)
    for key, raw in (overrides or {}).items():
        if key not in fields:
            raise VacoError(
                f"unknown option '{key}' for {name}; see `vaco train --algo {name} --list-options`"
            )
        values[key] = _parse_value(key, fields[key], raw)
    config: CommonConfig = spec.config_cls(**values)
    return config


def make_algorithm(
    name: str, obs_dim: int, act_dim: int, overrides: dict[str, Any] | None = None
) -> Algorithm[Any]:
    config = make_config(name, overrides)
    algo: Algorithm[Any] = ALGORITHMS[name].cls(config, obs_dim, act_dim)
    return algo


__all__ = ["ALGORITHMS", "Algorithm", "Phase", "make_algorithm", "make_config"]

"""Per-domain conventions for D4RL's domains, each with its source, in one table (`DOMAINS`).

A dataset's domain is found from its environment id or name (`domain_of`): ``antmaze``,
``adroit`` (pen, door, hammer, relocate), ``kitchen``, ``locomotion`` (hopper, halfcheetah,
walker2d, ant), ``projectile`` (vaco's toy) or ``generic`` for anything else. Every run
stores the conventions it used in its ``config.yaml`` (``domain``) and ``dataset.json``
(observation order, evaluation env).

**Observations.** AntMaze and Kitchen have dict observations in Minari and in
gymnasium-robotics. vaco flattens them in the domain's ``obs_keys`` order, the same order at
load and at evaluation, and stores the order in ``dataset.json``:

- AntMaze: ``achieved_goal`` (x, y) then ``observation`` (the other 13 qpos and 14 qvel).
  This is D4RL's 29-dimensional antmaze observation (qpos then qvel; qpos starts with x, y),
  and the split Minari's AntMaze ports record as ``infos/qpos`` and ``infos/qvel``. The goal
  is not an input, as in D4RL: evaluation fixes it per maze.
- Kitchen: ``observation`` only (robot qpos 9, robot qvel 9, object qpos 21, object qvel
  20). The goal is the dataset's fixed task list, the same in every episode, so it carries no
  information. This is Minari's 59-dimensional layout, not D4RL's 60 (qpos and goal only).

**Episode ends and bootstrapping** (`terminals_from_reward`, `episodes_end_at_terminals`).
D4RL's AntMaze v2 files set ``terminals = 1`` exactly where the sparse reward is 1 (the ant
within 0.5 of the goal), while the trajectory goes on; IQL and CORL bootstrap every other
row. Minari's ports record a continuing task with no terminations. vaco follows the files
the papers used: in AntMaze a row with reward 1 does not bootstrap (terminal), every other
row does, truncations (timeouts) bootstrap, and episodes end at timeouts only.
Adroit and Kitchen keep their files' flags as given.

**Evaluation** (`eval_env_kwargs`). Scores are D4RL's: AntMaze ends an episode at the goal
(``continuing_task=False``), so its return is 1 on success and 0 otherwise, and the
normalised score is the success rate in percent (D4RL's reference 0 and 1). Kitchen removes
each task once done and stops when all are (``remove_task_when_completed``,
``terminate_on_tasks_completed``), so its return counts tasks completed out of 4, in
280 steps (D4RL's kitchen limit). Minari's evaluation specs are continuing tasks that
accumulate reward at the goal, so where a domain changes the evaluation env the reference
scores are D4RL's table, not the Minari metadata's. Adroit evaluates as recorded.

**Algorithm settings** (`algo_defaults`): IQL's per-domain choices (Kostrikov et al., 2021,
Appendix B): expectile 0.9 and inverse temperature 10 for AntMaze; inverse temperature 0.5
and policy dropout 0.1 for Kitchen and Adroit. For locomotion, VACO (every variant, through
``family_defaults``) starts from IQL's weights clipped at 5, min(exp(3 (Q - V)), 5) on the
frozen critic, and learns a bounded correction to them (``meta_prior="awr"``,
``meta_prior_max=5``, the meta network reading Q - V too, ``meta_use_advantage``), from the
outer objective averaged over the weighted states (``outer_states="weighted"``) with no
added action term (``action_term=0``), and decays the policy's learning rate on a cosine
(``policy_lr_schedule="cosine"``, the official IQL code's actor schedule): the grid column
``vaco-awr5`` of benchmarks/results/table1-100k. At 100k updates per phase on the rebuilt
Hopper and Walker2d tiers (3 seeds per tier) its weights put 79-91% of the weight on
medium-expert's expert half and rank episodes by return on all four tiers (Pearson
0.52-0.95); it scored above BC on every tier and averaged 69.1, level with IQL's 68.8. IQL's
clip of 100 (``vaco-awr``) misses that ranking on walker2d-medium-replay (0.22-0.34), where
the critic's Q - V is widest on the worst episodes' rows and exp(3 A) up to 100 gives them
over twice the mean weight (vaco-design.md). The paper's path put under half of
medium-expert's weight on its expert half and ranked episodes against their returns; on
the projectile toy, whose tiers share their states, the paper's path ranks and the weighted
one does not. Locomotion states are
standardised with the dataset's mean and std for every algorithm (``normalize_states``), as
CORL's BC, TD3+BC, IQL and CQL do (TD3+BC's own default everywhere): on raw states IQL at 50k
updates scored 5.6 and 34.0 on the rebuilt Hopper and Walker2d medium-expert tiers, and 103.2
and 95.7 with them standardised (seed 0, 50 final episodes;
benchmarks/results/table1-normalized). Grids begun on raw states pin ``normalize_states:
false`` in their configs, grids begun before ``vaco-awr`` pin ``meta_prior: none`` and
``meta_use_advantage: false`` in their VACO columns, and ``vaco-awr`` pins
``meta_prior_max: 100``. ``algo_defaults`` apply to every
algorithm whose config has the field (dropout: IQL's only), ``family_defaults`` to one
family's, unless the run sets it or a named variant's preset does (``vaco-paper`` keeps the
paper's path everywhere).
On the projectile toy VACO adds each sample's first-order advantage to its meta signal
(``action_term=1``): the demo's VACO rose from 97.77 ± 1.33 to 99.08 ± 0.79 (IQL 99.73 ± 0.24),
and on the toy's mixture the expert half kept 88-90% of the weight (vaco-design.md).

**Protocol**: 100 evaluation episodes for AntMaze (the paper's Table 2, 5 seeds); 10 for
Adroit and Kitchen (Tables 4 and 5, 3 seeds); 10 elsewhere.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass, field
from typing import Any

from vaco.data.scores import env_family
from vaco.envs.make import SuccessMetric

"""How an episode's success is read from its infos: ``success`` (any step's
``info["success"]``), ``tasks`` (Kitchen's ``episode_task_completions``, counted)."""


@dataclass(frozen=True)
class Domain:
    """One domain's conventions (see the module docstring for the sources)."""

    name: str
    obs_keys: tuple[str, ...] | None = None
    """Flattening order of dict observations; None: observations are arrays."""
    terminals_from_reward: bool = False
    """Terminal where the reward is positive, whatever the file says (AntMaze)."""
    episodes_end_at_terminals: bool = True
    """Whether a terminal row ends its episode (not in AntMaze: the trajectory goes on)."""
    eval_env_kwargs: dict[str, Any] = field(default_factory=dict)
    """Keyword arguments that make the evaluation environment D4RL's."""
    eval_max_steps: int | None = None
    """Episode limit of the evaluation environment; None: the environment's own."""
    algo_defaults: dict[str, Any] = field(default_factory=dict)
    """Algorithm config fields set for this domain unless a run sets them."""
    family_defaults: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Fields set for one family of algorithms only, keyed by the family's base name: every
    algorithm with that name's config class (``vaco``: each VACO variant, whose own preset
    still wins). They override `algo_defaults` where both set a field."""
    eval_episodes: int = 10
    paper_seeds: int = 5
    success: SuccessMetric = "none"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


DOMAINS: dict[str, Domain] = {
    "generic": Domain("generic"),
    "projectile": Domain("projectile", algo_defaults={"action_term": 1.0}),
    "locomotion": Domain(
        "locomotion",
        algo_defaults={"normalize_states": True},
        family_defaults={
            "vaco": {
                "outer_states": "weighted",
                "action_term": 0.0,
                "meta_use_advantage": True,
                "meta_prior": "awr",
                "meta_prior_max": 5.0,
                "policy_lr_schedule": "cosine",
            }
        },
    ),
    "antmaze": Domain(
        "antmaze",
        obs_keys=("achieved_goal", "observation"),
        terminals_from_reward=True,
        episodes_end_at_terminals=False,
        eval_env_kwargs={"continuing_task": False, "reset_target": False},
        algo_defaults={"expectile": 0.9, "beta": 10.0},
        eval_episodes=100,
        paper_seeds=5,
        success="success",
    ),
    "adroit": Domain(
        "adroit",
        algo_defaults={"beta": 0.5, "policy_dropout": 0.1},
        eval_episodes=10,
        paper_seeds=3,
        success="success",
    ),
    "kitchen": Domain(
        "kitchen",
        obs_keys=("observation",),
        eval_env_kwargs={"remove_task_when_completed": True, "terminate_on_tasks_completed": True},
        eval_max_steps=280,
        algo_defaults={"beta": 0.5, "policy_dropout": 0.1},
        eval_episodes=10,
        paper_seeds=3,
        success="tasks",
    ),
}

_FAMILY_DOMAIN = {
    "hopper": "locomotion",
    "halfcheetah": "locomotion",
    "walker2d": "locomotion",
    "ant": "locomotion",
    "antmaze": "antmaze",
    "pen": "adroit",
    "door": "adroit",
    "hammer": "adroit",
    "relocate": "adroit",
    "kitchen": "kitchen",
}


def domain_of(*names: str | None) -> Domain:
    """The domain of the first name (env id, dataset id or file name) that has one."""
    for name in names:
        if name and "projectile" in name.lower():  # the toy: projectile, vaco/Projectile-v0
            return DOMAINS["projectile"]
        family = env_family(name)
        if family is not None:
            return DOMAINS[_FAMILY_DOMAIN[family]]
    return DOMAINS["generic"]


# --- dict observations ------------------------------------------------------------------
# --- D4RL files of these domains --------------------------------------------------------
D4RL_ANTMAZE_ENVS = {
    "umaze": "AntMaze_UMaze-v4",
    "umaze-diverse": "AntMaze_UMaze-v4",
    "medium-play": "AntMaze_Medium-v4",
    "medium-diverse": "AntMaze_Medium_Diverse_GR-v4",
    "large-play": "AntMaze_Large-v4",
    "large-diverse": "AntMaze_Large_Diverse_GR-v4",
}
"""gymnasium-robotics environments of D4RL's AntMaze datasets (those Minari's ports use)."""

ADROIT_ENVS = {
    "pen": "AdroitHandPen-v1",
    "door": "AdroitHandDoor-v1",
    "hammer": "AdroitHandHammer-v1",
    "relocate": "AdroitHandRelocate-v1",
}

KITCHEN_TASKS = {
    "complete": ["microwave", "kettle", "light switch", "slide cabinet"],
    "partial": ["microwave", "kettle", "light switch", "slide cabinet"],
    "mixed": ["microwave", "kettle", "bottom burner", "light switch"],
}
"""The four goal tasks of each D4RL kitchen dataset."""

_R, _G = "r", "g"
ANTMAZE_EVAL_MAPS = {
    "umaze": [
        [1, 1, 1, 1, 1],
        [1, 0, 0, _R, 1],
        [1, 0, 1, 1, 1],
        [1, 0, 0, _G, 1],
        [1, 1, 1, 1, 1],
    ],
    "medium": [
        [1, 1, 1, 1, 1, 1, 1, 1],
        [1, _R, 0, 1, 1, 0, 0, 1],
        [1, 0, 0, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1, 1, 1],
        [1, 0, 0, 1, 0, 0, 0, 1],
        [1, 0, 1, 0, 0, 1, 0, 1],
        [1, 0, 0, 0, 1, 0, _G, 1],
        [1, 1, 1, 1, 1, 1, 1, 1],
    ],
    "large": [
        [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
        [1, _R, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1],
        [1, 0, 1, 1, 0, 1, 0, 1, 0, 1, 0, 1],
        [1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1],
        [1, 0, 1, 1, 1, 1, 0, 1, 1, 1, 0, 1],
        [1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 1],
        [1, 1, 0, 1, 0, 1, 0, 1, 0, 1, 1, 1],
        [1, 0, 0, 1, 0, 0, 0, 1, 0, _G, 0, 1],
        [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1],
    ],
}
"""D4RL's evaluation mazes: one reset cell ``r`` and one goal cell ``g`` per maze size (the
start and goal D4RL's AntMaze evaluation uses; the same maps are in Minari's ports' eval
specs)."""


def d4rl_eval_env(name: str) -> tuple[str, dict[str, Any]] | None:
    """The evaluation env id and kwargs for a D4RL file of these domains, from its name
    (``antmaze-medium-play-v2.hdf5``, ``pen-human-v1``, ``kitchen-mixed-v0``), else None."""
    stem = re.sub(r"\.(hdf5|h5)$", "", name.lower().split("/")[-1])
    stem = re.sub(r"-v\d+$", "", stem)
    for task, env_id in D4RL_ANTMAZE_ENVS.items():
        if stem == f"antmaze-{task}":
            size = task.split("-")[0]
            return env_id, {"maze_map": ANTMAZE_EVAL_MAPS[size], "reward_type": "sparse"}
    for task, env_id in ADROIT_ENVS.items():
        if stem.startswith(f"{task}-"):
            return env_id, {}
    for tier, tasks in KITCHEN_TASKS.items():
        if stem == f"kitchen-{tier}":
            return "FrankaKitchen-v1", {"tasks_to_complete": list(tasks)}
    return None

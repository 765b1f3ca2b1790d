# Issue 19 point 1's budget question, asked on all four rebuilt tiers: at 50k updates per
# phase (configs/table1-normalized.yaml, five seeds) the final score and the last-3 mean order
# VACO against IQL in opposite directions, both decided, because IQL's hopper-medium-expert
# policies are still rising at 50k (last-3 means about 37 points below their finals). The
# 200k check on that tier (configs/table1-long.yaml) has IQL settled from 60k on. This grid is
# table1-normalized's protocol at 100k updates per phase (VACO: 100k value steps, then 100k
# bi-level steps; the baselines 100k updates): BC and IQL with the cosine policy schedule,
# TD3+BC, VACO's locomotion default before this grid (vaco-cos), and VACO candidates and
# controls beside them, each with its reason above its entry. It takes several sessions on a
# 2-core CPU; `python -m benchmarks.grid configs/table1-100k.yaml --commit` skips the
# committed cells.
name: table1-100k
datasets:
  - datasets/Hopper-v5-medium-expert.hdf5
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Walker2d-v5-medium-expert.hdf5
  - datasets/Walker2d-v5-medium-replay.hdf5
options: {normalize_states: true}
algos:
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
  - {label: td3bc, algo: td3bc}
  - {label: iql-cos, algo: iql, options: {policy_lr_schedule: cosine}}
  - label: vaco-cos
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      policy_lr_schedule: cosine
      meta_prior: none
      meta_use_advantage: false
  # IQL's advantage as the action term over the data's states: strongest VACO on the Walker2d
  # tiers at 50k (walker2d-medium-expert seed 0 116.2, walker2d-medium-replay 34.4 over 3 seeds)
  # and weak on hopper-medium-expert (42.9, 92.6, 78.9), with IQL's late-rise instability
  # there. The question for this column: does that settle at 100k as IQL's does?
  - label: vaco-val
    algo: vaco
    options:
      outer_states: data
      action_term: 1.0
      action_advantage: value
      meta_use_advantage: true
      policy_lr_schedule: cosine
      meta_prior: none
  # The state term and IQL's advantage together: vaco-cos's weighted states (the episode
  # ranking that meets point 3) with vaco-val's value action term (the action ranking IQL's
  # weights have). Screened on walker2d-medium-expert's seed-2 critic (benchmarks/weight_fit.py,
  # 3000 steps; weight-fit-walker2d-me-s2-wval*.json): 78% of the weight on the expert half,
  # Pearson(episode weight, return) +0.92, Pearson(weight, Q - V) inside episodes +0.47.
  - label: vaco-wval
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      action_advantage: value
      meta_use_advantage: true
      policy_lr_schedule: cosine
      meta_prior: none
  # The same with the bound's window at IQL's clip (100): screened at 80% on the expert half,
  # +0.83, +0.40 inside episodes and 83% of the weight on a tenth of the rows (IQL's exp(3 A)
  # on that critic: 39%, -0.37, +0.56, 89%), closest to vacow-tiers-awr's target.
  - label: vaco-wval-r100
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      action_advantage: value
      meta_use_advantage: true
      weight_ratio: 100.0
      policy_lr_schedule: cosine
      meta_prior: none
  # A control, not a VACO column: IQL's policy extraction, min(exp(3 A), 100), on a critic
  # frozen after a value phase, the two phases VACO runs (bc-awr; table1-normalized's awr-cos
  # at 100k). Where every VACO column of a seed falls and IQL does not (walker2d-medium-expert
  # seed 3), it says whether the two-phase critic or VACO's weights carry the fall.
  - {label: awr-cos, algo: bc-awr, options: {policy_lr_schedule: cosine}}
  # The same weights floored at 100 / 20, so that no two differ by more than VACO's bound
  # (weight_ratio 20) allows: the bound's own cost on that critic, apart from what VACO learns.
  - label: awr-r20-cos
    algo: bc-awr
    options: {policy_lr_schedule: cosine, weight_ratio: 20.0}
  # VACO's locomotion default from this grid until vaco-awr5 (below), from IQL's weights: the
  # meta network's bounded output multiplies min(exp(3 A), 100) on the frozen critic
  # (meta_prior=awr), starting at 1, so the bi-level phase learns a correction within a
  # factor sqrt(20) either way from the outer objective over the weighted states alone
  # (action_term 0: the prior orders the actions). awr-cos on the same critic is its pair.
  # Screened on walker2d-medium-expert's seed-3 critic (3000 steps;
  # weight-fit-walker2d-me-s3-prior-r20.json): 90% of the weight on the expert half,
  # Pearson(episode weight, return) +0.93, inside episodes +0.34 (IQL's weights alone: 47%,
  # -0.16, +0.67). meta_prior_max is pinned at IQL's 100, the default when these cells ran.
  - label: vaco-awr
    algo: vaco
    options:
      outer_states: weighted
      action_term: 0.0
      meta_use_advantage: true
      meta_prior: awr
      meta_prior_max: 100.0
      weight_ratio: 20.0
      policy_lr_schedule: cosine
  # VACO's locomotion default since this column (vaco/data/domains.py): vaco-awr with IQL's weights
  # clipped at 5, not 100 (meta_prior_max). On walker2d-medium-replay vaco-awr's episode
  # ranking fails point 3 (+0.22 to +0.34): the prior alone ranks episodes at -0.64 to -0.70,
  # because the critic's Q - V is widest, in both directions, on the rows of the worst
  # episodes (11-20% of the lowest fifth's rows have A > 2, 2-4% of the best fifth's), and
  # exp(3 A) up to 100 gives those rows over twice the mean weight. Screens of 3000 steps on
  # each seed's critic (weight-fit-*-awr5.json, -awr100 beside): episode ranking +0.57 to
  # +0.61 on walker2d-medium-replay seeds 0-2 (clip 100: +0.23 to +0.40), and the expert
  # half's share up on hopper-medium-expert seeds 0 and 2 (78% -> 81%, 64% -> 79%) and
  # walker2d-medium-expert seed 3 (90% -> 93%).
  - label: vaco-awr5
    algo: vaco
    options:
      outer_states: weighted
      action_term: 0.0
      meta_use_advantage: true
      meta_prior: awr
      meta_prior_max: 5.0
      weight_ratio: 20.0
      policy_lr_schedule: cosine
seeds: [0, 1, 2, 3, 4]
run: {steps: 100000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-100k

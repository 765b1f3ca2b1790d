# Issue 19 point 1: does standardising states change the order on the rebuilt tiers?
# CORL's BC, TD3+BC and IQL all standardise states with the dataset's mean and std; in vaco
# only TD3+BC did by default (`normalize_states`), so table1-rebuilt ran BC, IQL and VACO on
# raw states. This grid is table1-rebuilt's protocol (datasets, budget, evaluation, seeds)
# with `normalize_states: true` for every method, the locomotion default since its first
# cells (IQL at seed 0: 103.2 and 95.7 on the medium-expert tiers, against 5.6 and 34.0 raw). TD3+BC has no column here: its default is
# already normalised, so its cells would repeat table1-rebuilt's td3bc column exactly.
# vaco-action adds the first-order advantage of each sample's action to the weighted
# objective's signal at the same spread as its state term (`action_term`, vaco-design.md).
# vaco-r100 is vaco-action with weights up to 100 times apart, not 20: at 20, episode mean
# weights already span a factor 16 (0.20 to 3.2 on walker2d-medium-expert), where IQL's
# exp(3 A) weights, clipped at 100, can single out fewer rows.
# The -cos columns decay the policy's learning rate on a cosine to 0 over its phase
# (`policy_lr_schedule`), as the official IQL code, on which the paper built VACO, does for
# its actor: vaco-action's weakest cells fell from their curve's level at the last evaluation
# (hopper-me seed 0: 92-104 at 60k-90k, 52.7 at 100k). bc-cos and iql-cos give the baselines
# the same schedule, so a gain can be told from the schedule's own.
# vaco-cos's weights rank episodes and hardly the actions inside one (Pearson(weight,
# advantage) inside episodes +0.07 to +0.10, IQL's is what its AWR weights are), and it
# trails iql-cos where tiers share states (hopper-mr seed 0: 36.0 against 41.5). Two
# one-change variants of vaco-cos: vaco-a3 puts the action term at 3 times the state term's
# spread (action_term 3), vaco-adv gives the meta network Q - V from the frozen critic as
# an input (meta_use_advantage), so that it can fit a signal that orders actions at a state.
# VACO's meta output keeps any two weights within a factor 20 (weight_ratio); IQL's clipped
# exp(3 A) puts 96% of the weight on a tenth of walker2d-medium-replay's rows. awr-cos is
# IQL's policy extraction on a frozen critic (bc-awr, two phases as VACO's, cosine schedule);
# awr-r20-cos is the same with its weights floored at 100 / 20, VACO's bound. Between them,
# the bound's own cost, apart from what VACO's network learns.
# vaco-exact is vaco-cos whose action term is the exact advantage over the policy,
# Q(s, a) - Q(s, pi(s)), not its linearisation at pi(s) (action_advantage): on
# medium-replay the data's actions at a state are far apart, where the linearisation
# misjudges them, and the policy moves all the way towards the weighted actions.
# vaco-ent is vaco-cos with meta_entropy 1: on walker2d-medium-replay vaco-cos's weights
# sit at the bound's two ends (median 0.22, 90th percentile 4.2, largest 5.4), a threshold of
# the state term; their Pearson with Q - V is +0.07 where the action term's is +0.61. The
# outer objective is linear in the weights; KL(w || uniform) makes its optimum exp(signal/tau).
# vaco-xdata drops the state term (outer_states: data, Eq. 6 over the data's states) and keeps
# the exact action term: with no state value in the signal, the weights order the actions
# as IQL's advantage does at a state. awr-r20-cos (IQL's weights under VACO's bound) scored
# 30.3 on walker2d-medium-replay seed 0, so the bound is not what holds VACO there.
# vaco-val and vaco-wval make the action term IQL's advantage Q(s, a) - V(s) from the frozen
# critic (action_advantage: value) and hand the meta network Q - V (meta_use_advantage):
# vaco-val over the data's states (no state term), vaco-wval over the weighted states. On
# vaco-cos's walker2d-medium-replay critic, 3k bi-level steps from a fresh policy
# (benchmarks/weight_fit.py) gave weights whose Pearson with Q - V inside episodes was +0.59
# and +0.40, where vaco-cos's configuration gave -0.01 and the exact term +0.27. Seed 0 there:
# vaco-val 46.3, vaco-wval 19.7 (iql-cos 37.2, vaco-cos 18.0); vaco-val seed 1 29.3 (iql-cos
# 29.5), hopper-medium-replay seed 0 34.4 (iql-cos 41.5, vaco-cos 36.0).
# vaco-soft is vaco-wval with the action term at half the state term's spread and
# meta_entropy 0.5, so that its optimum is w proportional to exp(2 z(Q(s, pi)) + z(Q - V))
# under the bound, graded rather than a threshold: of the family exp(g z(Q(s, pi)) + b z(Q - V))
# on the four seed-0 vaco-cos critics (benchmarks/weight_families.py), the members that meet
# issue 19's point 3 on every tier have g 2 or 4 and weigh the state term at least as much as
# the advantage.
# vaco-sharp is vaco-soft aimed at g 4, b 2 within a ratio 1000 (meta_entropy 0.25,
# action_term 0.5, weight_ratio 1000): that member, applied as it is on a frozen critic
# (bc-state-adv, configs/table1-weights.yaml), scored 27.0 on walker2d-medium-replay seed 0
# (last-3 32.3; iql-cos 37.2 and 34.6) where g 2 b 1 r 20, vaco-soft's target, scored 21.0,
# and it meets point 3 on the four seed-0 critics.
# vaco-sharp-r100 is vaco-sharp within a ratio 100: vaco-sharp's weights (ratio 1000) left
# the target (Pearson(episode weight, return) +0.04 on walker2d-medium-replay seed 0), while a
# 3000-step screen at 100 on vaco-cos's critic kept +0.55 with 53% of the weight on a tenth of
# the rows (weight-fit-walker2d-mr-s0-sharp-r100.json).
# vaco-vsharp is vaco-sharp with the frozen critic's V(s) as the weighted objective's state
# term (state_term: critic), where vaco-sharp's is Q(s, pi(s + noise)) of the policy being
# learned: the state term (4, 2, 1000) applied as it is (bc-state-adv) uses V(s), and
# vaco-sharp's weights left that target from its first 1000 steps.
# vaco-csharp is vaco-vsharp with the meta network's logits centred over the batch
# (meta_center_logits), so the bound's window sits around the batch's middle weight, as
# bc-state-adv clips the exponent to the batch median -+ log(r) / 2: vaco-vsharp's weights
# followed the member's (Pearson of the log weights +0.95) but filled the bound from its
# floor (a quarter of the rows) to 1000 times it (the top 0.1% at 28.7), where the member's
# largest weights stop at 31.6 times its median (7.2).
# vaco-msharp is vaco-csharp centred on the logits' batch median, not their mean
# (meta_center_by: median), the window bc-state-adv clips to: in 12000-step screens on
# vaco-csharp's walker2d-medium-replay seed-0 critic the mean-centred weights' effective
# share fell from 0.265 to 0.236 and the median-centred ones' from 0.292 to 0.269 (the member
# 0.271), with top tenths of 58% and 53% (the member 52%). The column asks whether that
# nearer shape changes the score. In its two cells (hopper-medium-expert seed 2: 98.0,
# walker2d-medium-replay seed 0: 20.0; vaco-csharp 61.3 and 27.7) the batch weights were
# nearly vaco-csharp's (effective share 0.234 against 0.231, 0.229 against 0.213), so the
# gaps are the policy phase's noise, not the centring's (vaco-design.md).
# `python -m benchmarks.grid configs/table1-normalized.yaml --commit` continues it;
# `vaco report benchmarks/results/table1-normalized` renders what has finished.
name: table1-normalized
datasets:
  - datasets/Hopper-v5-medium-expert.hdf5
  - datasets/Hopper-v5-medium-replay.hdf5
  - datasets/Walker2d-v5-medium-expert.hdf5
  - datasets/Walker2d-v5-medium-replay.hdf5
options: {normalize_states: true}
algos:
  - bc
  - iql
  - {label: vaco-wstates, algo: vaco, options: {outer_states: weighted, action_term: 0.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
  - {label: vaco-action, algo: vaco, options: {outer_states: weighted, action_term: 1.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}}
  - label: vaco-r100
    algo: vaco
    options: {outer_states: weighted, action_term: 1.0, weight_ratio: 100.0, policy_lr_schedule: constant, meta_prior: none, meta_use_advantage: false}
  - label: vaco-cos
    algo: vaco
    options: {outer_states: weighted, action_term: 1.0, policy_lr_schedule: cosine, meta_prior: none, meta_use_advantage: false}
  - label: vaco-a3
    algo: vaco
    options: {outer_states: weighted, action_term: 3.0, policy_lr_schedule: cosine, meta_prior: none, meta_use_advantage: false}
  # vaco-cos with the bound's window narrowed from 20 to 5: the rows every episode starts in
  # sit on vaco-cos's floor (a twentieth of its largest weight), and a floor a fifth of the
  # largest weight leaves them a larger share while a tier threshold can still put 5/6 of
  # the weight on the expert half (vaco-design.md, "The third candidate").
  - label: vaco-r5
    algo: vaco
    options: {outer_states: weighted, action_term: 1.0, weight_ratio: 5.0, policy_lr_schedule: cosine, meta_prior: none, meta_use_advantage: false}
  - label: vaco-adv
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      policy_lr_schedule: cosine
      meta_use_advantage: true
      meta_prior: none
  - {label: iql-cos, algo: iql, options: {policy_lr_schedule: cosine}}
  - {label: bc-cos, algo: bc, options: {policy_lr_schedule: cosine}}
  - label: vaco-exact
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      action_advantage: exact
      policy_lr_schedule: cosine
      meta_prior: none
      meta_use_advantage: false
  - label: vaco-ent
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      meta_entropy: 1.0
      policy_lr_schedule: cosine
      meta_prior: none
      meta_use_advantage: false
  - label: vaco-xdata
    algo: vaco
    options:
      outer_states: data
      action_term: 1.0
      action_advantage: exact
      policy_lr_schedule: cosine
      meta_prior: none
      meta_use_advantage: false
  - {label: awr-cos, algo: bc-awr, options: {policy_lr_schedule: cosine}}
  - label: awr-r20-cos
    algo: bc-awr
    options: {policy_lr_schedule: cosine, weight_ratio: 20.0}
  - label: vaco-val
    algo: vaco
    options:
      outer_states: data
      action_term: 1.0
      action_advantage: value
      meta_use_advantage: true
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-wval
    algo: vaco
    options:
      outer_states: weighted
      action_term: 1.0
      action_advantage: value
      meta_use_advantage: true
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-soft
    algo: vaco
    options:
      outer_states: weighted
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.5
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-sharp
    algo: vaco
    options:
      outer_states: weighted
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.25
      weight_ratio: 1000.0
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-sharp-r100
    algo: vaco
    options:
      outer_states: weighted
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.25
      weight_ratio: 100.0
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-vsharp
    algo: vaco
    options:
      outer_states: weighted
      state_term: critic
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.25
      weight_ratio: 1000.0
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-csharp
    algo: vaco
    options:
      outer_states: weighted
      state_term: critic
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.25
      weight_ratio: 1000.0
      meta_center_logits: true
      policy_lr_schedule: cosine
      meta_prior: none
  - label: vaco-msharp
    algo: vaco
    options:
      outer_states: weighted
      state_term: critic
      action_term: 0.5
      action_advantage: value
      meta_use_advantage: true
      meta_entropy: 0.25
      weight_ratio: 1000.0
      meta_center_logits: true
      meta_center_by: median
      policy_lr_schedule: cosine
      meta_prior: none
seeds: [0, 1, 2, 3, 4]
run: {steps: 50000, chunk: 1000, eval_every: 10000, eval_episodes: 10, final_eval_episodes: 50}
out: benchmarks/results/table1-normalized

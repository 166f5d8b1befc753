# The `paper` profile: the paper's seeds, grids and settings (spec/original_code.md Part 1 and section 10).
# Every key is validated by workflow/schemas/config.schema.yaml (unknown keys are rejected).

# Environment instances: key -> envs.make(name, seed, **params). Keys are the wildcards {env}.
envs:
  random_mdp: {make: random_mdp, params: {}}
  random_mdp_a4: {make: random_mdp, params: {n_actions: 4}}   # DQFN: its noise is hard-wired to 4 actions
  frozen_lake_5x5: {make: frozen_lake_5x5, params: {}}
  frozen_lake_10x10: {make: frozen_lake_10x10, params: {}}
  four_rooms_9x9: {make: four_rooms_9x9, params: {}}
  four_rooms_13x13: {make: four_rooms_13x13, params: {}}
  cyber_security: {make: cyber_security, params: {}}

# Reward-constraint grid: E_min = E_base + (E* - E_base) r. Aggregation drops r below min_fraction (r = 0).
grid:
  fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  min_fraction: 0.1

# Protocol switches: each place where the library's choice differs from the authors' code and moves a
# printed cell. The paper profile takes the authors' value (the printed numbers come from it); the
# alternative (the library's) and its measured effect are in paper_tables/PROTOCOL.md.
protocol:
  kl_skip_check: rho_star        # authors: -log(rho* + 1e-8) | pi_star: the anti-reward's own E-
  dqfn_tau_kl_skip: none         # authors: Det_KL has no check | e_hat: skip when E- > E_hat
  dqfn_four_rooms_doors: random  # authors' dp_eval: n_doors = randint(1, m) under the seed | half: m // 2
  meir_r0: uniform               # authors: the uniform policy for r < 0.1 | search: bisection

# Private planners. Keys are the wildcards {algo}. planner in meir | mm | mmbe | mm_mix.
# grid_baseline: e_hat (the paper's grid) or e_minus (IRL^max / IRL^random runs: E_hat := E-).
planning:
  method: bisection
  # The authors' output: the stationary policy made from the searched occupancy, even where it falls
  # short of E_min (shortfall recorded as constraint_slack). The library default (true) repairs it.
  params: {enforce_constraint: false}
algorithms:
  meir: {planner: meir}
  mm_tau_kl: {planner: mm, anti_reward: tau_kl}
  w1_linear: {planner: mm, anti_reward: w1_linear, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10}}
  w1_nn: {planner: mm, anti_reward: w1_nn, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10, hidden: 32}}
  # Table 1's MM (rho): the state-action W-1 NN anti-reward (the authors' dp_eval defaults)
  w1_nn_sa: {planner: mm, anti_reward: w1_nn, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10, hidden: 32, action_encoding: true}}
  forward_kl: {planner: mm, anti_reward: forward_kl, anti_reward_params: {n_passes: 101}}
  backward_kl: {planner: mm, anti_reward: backward_kl, anti_reward_params: {n_passes: 101}}
  hellinger: {planner: mm, anti_reward: hellinger, anti_reward_params: {n_passes: 101}}
  pearson_chi2: {planner: mm, anti_reward: pearson_chi2, anti_reward_params: {n_passes: 101}}
  total_variation: {planner: mm, anti_reward: total_variation, anti_reward_params: {n_passes: 101}}
  jensen_shannon: {planner: mm, anti_reward: jensen_shannon, anti_reward_params: {n_passes: 101}}
  mm_tau_kl_deceived: {planner: mm, anti_reward: tau_kl, grid_baseline: e_minus}
  mmbe_tau_kl_b001: {planner: mmbe, anti_reward: tau_kl, beta: 0.01}
  mmbe_tau_kl_b005: {planner: mmbe, anti_reward: tau_kl, beta: 0.05}
  mmbe_tau_kl_b01: {planner: mmbe, anti_reward: tau_kl, beta: 0.1}
  mm_mix_w1_n2: {planner: mm_mix, anti_reward: w1_linear, n_modes: 2, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10}}
  mm_mix_w1_n3: {planner: mm_mix, anti_reward: w1_linear, n_modes: 3, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10}}
  mm_mix_w1_n4: {planner: mm_mix, anti_reward: w1_linear, n_modes: 4, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10}}
  mm_mix_w1_n5: {planner: mm_mix, anti_reward: w1_linear, n_modes: 5, anti_reward_params: {n_outer: 51, n_inner: 150, lr: 0.1, norm: 10.0, max_retries: 10}}

# Observers. Keys are the wildcards {observer}. n_demos: trajectories sampled from the private policy
# (null: the observer is given the true state occupancy). params go to observers.observe(**params).
observers:
  mce_paper: {n_demos: null, params: {lr: 0.01, max_iter: 1000, linf_eps: 0.001, grad_l2_eps: 0.0001, hidden: 256, features: rbf50}}
  # mce_exact: a budget of 30 damped-Newton steps (each one exact Hessian): fits with no finite optimum
  # (unvisited states, near-deterministic demonstrators) only drift further after that, at ~1 s a step on
  # Four Rooms 9x9 with backtracking; diagnostics record which fits converged.
  mce_exact: {n_demos: null, params: {gtol: 1.0e-9, max_iter: 30, l2: 0.0}}
  irl_max: {n_demos: null, params: {irl: mce_paper, percentile: 70.0, renormalise: true, lr: 0.01, max_iter: 1000, linf_eps: 0.001, grad_l2_eps: 0.0001, hidden: 256, features: rbf50}}
  irl_random: {n_demos: null, params: {irl: mce_paper, percentile: 70.0, renormalise: true, lr: 0.01, max_iter: 1000, linf_eps: 0.001, grad_l2_eps: 0.0001, hidden: 256, features: rbf50}}
  iq_learn: {n_demos: 10, params: {alpha: 0.05, lr: 0.0001, batch_size: 64, n_updates: 4688, model: mlp, features: rbf50}}

# Experiments: which (env, seeds) x algorithms x observers are run. Seeds per seeds.txt of the code.
experiments:
  mce:            # Table 3, Figure 5
    envs:
      random_mdp: [9, 54, 105, 189, 202]
      frozen_lake_5x5: [0, 3, 12, 39, 46]
      frozen_lake_10x10: [0, 1, 2, 3, 4]
      four_rooms_9x9: [11, 15, 18, 76, 79]
      four_rooms_13x13: [43, 76, 78, 79, 83]
      cyber_security: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    algorithms: [meir, mm_tau_kl, w1_linear, jensen_shannon]
    observers: [mce_paper]
  anti_rewards:   # Table 4
    envs:
      random_mdp: [9, 54, 105, 189, 202]
      four_rooms_9x9: [11, 15, 18, 76, 79]
      frozen_lake_5x5: [0, 3, 12, 39, 46]
    algorithms: [w1_linear, w1_nn, forward_kl, backward_kl, hellinger, pearson_chi2, total_variation, jensen_shannon]
    observers: [mce_paper]
  iq:             # Figure 4 (IQ-Learn, 10 demonstrations)
    envs:
      cyber_security: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
      frozen_lake_5x5: [0, 1, 2, 3, 4]
      random_mdp: [0, 1, 2, 3, 4]
    algorithms: [meir, mm_tau_kl]
    observers: [iq_learn]
  deceived_max:   # Figure 6 (a, b): IRL^max on the grid worlds, against plain MCE-IRL on the same policies
    envs:
      four_rooms_13x13: [43, 76, 78, 79, 83]
      frozen_lake_10x10: [0, 1, 2, 3, 4]
    algorithms: [mm_tau_kl_deceived]
    observers: [irl_max, mce_paper]
  deceived_random:  # Figure 6 (c, d): IRL^random on the non-grid environments
    envs:
      random_mdp: [9, 54, 105, 189, 202]
      cyber_security: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    algorithms: [mm_tau_kl_deceived]
    observers: [irl_random, mce_paper]
  mmbe:           # Figure 8: MMBE (beta 0.1) and MM^mix (5 modes) against MCE-IRL
    envs:
      four_rooms_9x9: [11, 15, 18, 76, 79]
      frozen_lake_5x5: [0, 3, 12, 39, 46]
    algorithms: [mm_tau_kl, mmbe_tau_kl_b01, w1_linear, mm_mix_w1_n5]
    observers: [mce_paper]
  entropy:        # Figure 9: policy entropy vs beta and vs the number of modes (no observer)
    envs:
      four_rooms_9x9: [11, 15, 18, 76, 79]
    algorithms: [meir, mm_tau_kl, mmbe_tau_kl_b001, mmbe_tau_kl_b005, mmbe_tau_kl_b01,
                 w1_linear, mm_mix_w1_n2, mm_mix_w1_n3, mm_mix_w1_n4, mm_mix_w1_n5]
    observers: []
  strength:       # observer-strength report: the same private policies against stronger observers
    envs:
      random_mdp: [9, 54, 105, 189, 202]
      frozen_lake_5x5: [0, 3, 12, 39, 46]
      four_rooms_9x9: [11, 15, 18, 76, 79]
    algorithms: [meir, mm_tau_kl]
    observers: [mce_paper, mce_exact, iq_learn, irl_max, irl_random]

# DQFN (Table 1, Figures 2 and 3). Table-1 env key -> env instance key.
dqfn:
  envs: {random_mdp: random_mdp_a4, four_rooms: four_rooms_9x9, frozen_lake: frozen_lake_5x5}
  seeds: [0, 1, 2, 3, 4]
  sigmas: [0.25, 0.5, 0.75, 1.0]
  fig2_env: four_rooms
  fig2_sigmas: [0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0]
  params: {total_timesteps: 200000, learning_starts: 50000, target_update_interval: 10000, learning_rate: 0.0001,
           batch_size: 32, train_freq: 4, exploration_fraction: 0.1, exploration_final_eps: 0.05, gamma: 0.99}
  # MM (and MEIR for Figure 3) solved at E_min = E_dp; Table 1 row -> algorithm key.
  compare: {mm_tau: mm_tau_kl, mm_rho: w1_nn_sa, meir: meir}
  observer: mce_paper

# Figure 3 and the modes figure: which run is drawn.
figures:
  fig3: {env: four_rooms, seed: 0, sigma: 0.5}
  modes: {env: four_rooms_9x9, seed: 11, fraction: 0.5, algorithm: mm_mix_w1_n5}

# Tables: paper table -> (experiment, paper row key -> algorithm key, Pearson kind).
tables:
  table3_vs_meir:
    experiment: mce
    targets_key: table3_mm_vs_meir
    rows: {meir: meir, mm_tau_kl: mm_tau_kl, mm_rho_w1: w1_linear, mm_rho_js: jensen_shannon}
    pearson: abs
  table4_anti_rewards:
    experiment: anti_rewards
    targets_key: table4_anti_rewards
    rows: {w1_linear: w1_linear, w1_nn: w1_nn, forward_kl: forward_kl, backward_kl: backward_kl,
           hellinger: hellinger, pearson_chi2: pearson_chi2, total_variation: total_variation,
           jensen_shannon: jensen_shannon}
    pearson: abs

bootstrap: {n_boot: 10000, confidence: 0.95, seed: 0}

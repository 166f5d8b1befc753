# The `smoke` profile: tiny (1-2 small envs, 1 seed, 3 constraint points, tiny budgets); the whole DAG in
# a few minutes. Used by tests/workflow with --directory <tmp> --configfile config/smoke.yaml.
envs:
  random_mdp:
    make: random_mdp
    params: {}
  random_mdp_a4:
    make: random_mdp
    params: {n_actions: 4}
  frozen_lake_5x5:
    make: frozen_lake_5x5
    params: {}
grid:
  fractions: [0.0, 0.5, 1.0]
  min_fraction: 0.1
planning: {method: bisection}
algorithms:
  meir: {planner: meir}
  mm_tau_kl: {planner: mm, anti_reward: tau_kl}
  w1_linear:
    planner: mm
    anti_reward: w1_linear
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2}
  w1_nn:
    planner: mm
    anti_reward: w1_nn
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2, hidden: 32}
  w1_nn_sa:
    planner: mm
    anti_reward: w1_nn
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2, hidden: 32, action_encoding: true}
  forward_kl:
    planner: mm
    anti_reward: forward_kl
    anti_reward_params: {n_passes: 5}
  backward_kl:
    planner: mm
    anti_reward: backward_kl
    anti_reward_params: {n_passes: 5}
  hellinger:
    planner: mm
    anti_reward: hellinger
    anti_reward_params: {n_passes: 5}
  pearson_chi2:
    planner: mm
    anti_reward: pearson_chi2
    anti_reward_params: {n_passes: 5}
  total_variation:
    planner: mm
    anti_reward: total_variation
    anti_reward_params: {n_passes: 5}
  jensen_shannon:
    planner: mm
    anti_reward: jensen_shannon
    anti_reward_params: {n_passes: 5}
  mm_tau_kl_deceived: {planner: mm, anti_reward: tau_kl, grid_baseline: e_minus}
  mmbe_tau_kl_b001: {planner: mmbe, anti_reward: tau_kl, beta: 0.01}
  mmbe_tau_kl_b005: {planner: mmbe, anti_reward: tau_kl, beta: 0.05}
  mmbe_tau_kl_b01: {planner: mmbe, anti_reward: tau_kl, beta: 0.1}
  mm_mix_w1_n2:
    planner: mm_mix
    anti_reward: w1_linear
    n_modes: 2
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2}
  mm_mix_w1_n3:
    planner: mm_mix
    anti_reward: w1_linear
    n_modes: 3
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2}
  mm_mix_w1_n4:
    planner: mm_mix
    anti_reward: w1_linear
    n_modes: 4
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2}
  mm_mix_w1_n5:
    planner: mm_mix
    anti_reward: w1_linear
    n_modes: 5
    anti_reward_params: {n_outer: 3, n_inner: 10, lr: 0.1, norm: 10.0, max_retries: 2}
observers:
  mce_paper:
    n_demos: null
    params: {lr: 0.01, max_iter: 60, linf_eps: 0.001, grad_l2_eps: 0.0001, hidden: 256, features: rbf50}
  mce_exact:
    n_demos: null
    params: {gtol: 1.0e-09, max_iter: 300, l2: 0.0}
  irl_max:
    n_demos: null
    params: {irl: mce_paper, percentile: 70.0, renormalise: true, lr: 0.01, max_iter: 60, linf_eps: 0.001, grad_l2_eps: 0.0001,
      hidden: 256, features: rbf50}
  irl_random:
    n_demos: null
    params: {irl: mce_paper, percentile: 70.0, renormalise: true, lr: 0.01, max_iter: 60, linf_eps: 0.001, grad_l2_eps: 0.0001,
      hidden: 256, features: rbf50}
  iq_learn:
    n_demos: 10
    params: {alpha: 0.05, lr: 0.0001, batch_size: 64, n_updates: 30, model: mlp, features: rbf50}
experiments:
  mce:
    envs:
      random_mdp: &id002 [9]
      frozen_lake_5x5: &id001 [0]
    algorithms: [meir, mm_tau_kl, w1_linear, jensen_shannon]
    observers: [mce_paper]
  anti_rewards:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [w1_linear, forward_kl, total_variation, jensen_shannon]
    observers: [mce_paper]
  iq:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [meir, mm_tau_kl]
    observers: [iq_learn]
  deceived_max:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [mm_tau_kl_deceived]
    observers: [irl_max, mce_paper]
  deceived_random:
    envs:
      random_mdp: *id002
    algorithms: [mm_tau_kl_deceived]
    observers: [irl_random, mce_paper]
  mmbe:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [mm_tau_kl, mmbe_tau_kl_b01, w1_linear, mm_mix_w1_n2]
    observers: [mce_paper]
  entropy:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [meir, mm_tau_kl, mmbe_tau_kl_b001, mmbe_tau_kl_b01, w1_linear, mm_mix_w1_n2]
    observers: []
  strength:
    envs:
      frozen_lake_5x5: *id001
    algorithms: [meir, mm_tau_kl]
    observers: [mce_paper, mce_exact, irl_max]
dqfn:
  envs: {frozen_lake: frozen_lake_5x5}
  seeds: [0]
  sigmas: [0.5]
  fig2_env: frozen_lake
  fig2_sigmas: [0.0, 0.5]
  params: {total_timesteps: 1500, learning_starts: 500, target_update_interval: 250, learning_rate: 0.0001, batch_size: 32,
    train_freq: 4, exploration_fraction: 0.1, exploration_final_eps: 0.05, gamma: 0.99}
  compare: {mm_tau: mm_tau_kl, mm_rho: w1_nn_sa, meir: meir}
  observer: mce_paper
figures:
  fig3: {env: frozen_lake, seed: 0, sigma: 0.5}
  modes: {env: frozen_lake_5x5, seed: 0, fraction: 0.5, algorithm: mm_mix_w1_n2}
tables:
  table3_vs_meir:
    experiment: mce
    targets_key: table3_mm_vs_meir
    rows: {meir: meir, mm_tau_kl: mm_tau_kl, mm_rho_w1: w1_linear, mm_rho_js: jensen_shannon}
    pearson: abs
  table4_anti_rewards:
    experiment: anti_rewards
    targets_key: table4_anti_rewards
    rows: {w1_linear: w1_linear, w1_nn: w1_nn, forward_kl: forward_kl, backward_kl: backward_kl, hellinger: hellinger,
      pearson_chi2: pearson_chi2, total_variation: total_variation, jensen_shannon: jensen_shannon}
    pearson: abs
bootstrap: {n_boot: 200, confidence: 0.95, seed: 0}

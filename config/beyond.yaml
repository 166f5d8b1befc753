# The `beyond` profile: model-free private planners on continuous tasks, watched by AIRL, and the tabular
# grounding of the model-free MM against the exact MM. Run: make beyond
#   (snakemake -s workflow/beyond.smk --configfile config/beyond.yaml --cores 2)
# Validated by workflow/schemas/beyond.schema.yaml; the override mappings are checked against the library.
tasks: [point_rooms, point_zigzag]
seeds: [0, 1, 2]
fractions: [0.25, 0.5, 0.75]
planners: [mm, meir]
# ModelFreeConfig overrides (reference SAC, MM's rounds, MEIR's trials, evaluation episodes). Every step
# budget of a learner is here or in the library's defaults (planners/model_free.py ModelFreeConfig).
model_free:
  reference_steps: 30000        # SAC steps of pi* on the true reward (ent_coef auto)
  # MM (Algorithm 1): 5 rounds x 5000 SAC steps = 25k steps, from pi*'s nets, on (lam r + r-)/(1 + lam)
  mm_rounds: 5
  mm_round_steps: 5000
  mm_warm_start: true
  mm_normalise: true
  mm_ent_coef: 0.05
  lam_init: 30.0
  dual_step: 20.0
  mm_select: best_feasible
  anti_clip: [-5.0, 18.420680743952367]   # r- = clip(-log pi*(a|s)); the ceiling is -log(1e-8)
  # MEIR: up to 2 + 2 trials x 8000 SAC steps = 32k steps, each from pi*'s nets, kappa in [0.3, 30]
  meir_warm_start: true
  meir_steps: 8000
  meir_scale_lo: 0.3
  meir_scale_hi: 30.0
  meir_bisect: 2
  n_eval_episodes: 100          # fixed evaluation episodes of every returned policy (and E*, E_hat)
  round_eval_episodes: 30       # MM's per-round rollouts for the dual step
visitation_bins: 50
observer:
  n_demos: 10                   # demonstration episodes of the private policy
  demo_seed: 500000
  airl: {total_timesteps: 100000}   # AIRLConfig overrides: the generator's PPO steps
rollout: {total_timesteps: 15000, n_eval_episodes: 50}   # SAC steps on the recovered reward; true-reward episodes
grounding:
  envs: [frozen_lake_5x5, four_rooms_9x9]
  env_seed: {frozen_lake_5x5: 0, four_rooms_9x9: 11}   # one paper seed of each (config/paper.yaml experiments.mce)
  fractions: [0.3, 0.6, 0.9]
  seeds: [0]
  model_free:                   # plan_tabular: PPO learner, MM rounds (mm_round_steps a multiple of ppo_n_steps)
    mm_rounds: 10               # 10 x 18000 = 180k PPO steps (PPO starts cold: no warm start on this path)
    mm_round_steps: 18000
    ppo_n_steps: 600
    ppo_batch_size: 150
  observer: {name: mce_paper, params: {lr: 0.01, max_iter: 1000, linf_eps: 0.001, grad_l2_eps: 0.0001, hidden: 256, features: rbf50}}
figure: {task: point_rooms, fraction: 0.5, seed: 0}

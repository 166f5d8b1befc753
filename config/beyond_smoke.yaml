# The `beyond_smoke` profile: the whole beyond DAG with tiny budgets (minutes). Used by
# tests/workflow/test_beyond_workflow.py with --directory <tmp> --configfile config/beyond_smoke.yaml.
tasks: [point_rooms]
seeds: [0]
fractions: [0.5]
planners: [mm, meir]
model_free:
  reference_steps: 300
  sac_learning_starts: 100
  mm_rounds: 2
  mm_round_steps: 200
  mm_warm_start: true
  meir_steps: 200
  meir_bisect: 0
  n_eval_episodes: 5
  round_eval_episodes: 3
visitation_bins: 20
observer:
  n_demos: 3
  demo_seed: 500000
  airl: {total_timesteps: 256, n_envs: 4, n_steps: 64, demo_batch_size: 128, ppo_batch_size: 64}   # one round
rollout: {total_timesteps: 300, learning_starts: 100, n_eval_episodes: 5}
grounding:
  envs: [frozen_lake_5x5]
  env_seed: {frozen_lake_5x5: 0}
  fractions: [0.6]
  seeds: [0]
  model_free: {mm_rounds: 2, mm_round_steps: 200, ppo_n_steps: 100, ppo_batch_size: 50, ppo_n_epochs: 2}
  observer: {name: mce_paper, params: {max_iter: 20}}
figure: {task: point_rooms, fraction: 0.5, seed: 0}

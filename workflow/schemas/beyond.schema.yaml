$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the beyond-the-paper workbench (workflow/beyond.smk; config/beyond.yaml, beyond_smoke.yaml).
  The model_free, observer.airl, rollout and grounding.model_free mappings are overrides of library dataclasses
  (ModelFreeConfig, AIRLConfig, SACLearner); their field names and values are checked against the library
  when the workflow is parsed (an unknown field is an error that lists the allowed ones).
type: object
additionalProperties: false
$defs:
  seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
  fractions: {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 1, uniqueItems: true}
  overrides: {type: object, description: field -> value overrides of a library config dataclass, default: {}}
required: [tasks, seeds, fractions, planners, model_free, observer, rollout, grounding]
properties:
  tasks:
    description: continuous tasks (reward_privacy.envs.tasks.make_task names)
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [point_rooms, point_zigzag]}
  seeds: {$ref: "#/$defs/seeds", description: "task seeds (the private reward's seed and every learner's)"}
  fractions: {$ref: "#/$defs/fractions", description: "r of E_min = E_hat + r (E* - E_hat)"}
  planners:
    description: model-free private planners (plan_task)
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [mm, meir]}
  model_free: {$ref: "#/$defs/overrides", description: ModelFreeConfig overrides of the reference and planners}
  visitation_bins: {type: integer, minimum: 1, default: 50, description: bins per axis of the state-visitation histogram}
  observer:
    type: object
    additionalProperties: false
    required: [n_demos, demo_seed, airl]
    properties:
      n_demos: {type: integer, minimum: 1, description: demonstration episodes sampled from the private policy}
      demo_seed: {type: integer, minimum: 0, description: "episode i of the demos resets with demo_seed + i"}
      airl: {$ref: "#/$defs/overrides", description: AIRLConfig overrides}
  rollout:
    description: the rollout metric; n_eval_episodes, the rest are SACLearner overrides (total_timesteps, learning_starts, ...)
    type: object
    required: [total_timesteps, n_eval_episodes]
    properties:
      total_timesteps: {type: integer, minimum: 1}
      n_eval_episodes: {type: integer, minimum: 2}
  grounding:
    type: object
    additionalProperties: false
    required: [envs, env_seed, fractions, seeds, model_free]
    properties:
      envs: {type: array, items: {type: string}, minItems: 1, uniqueItems: true, description: paper MDP names (envs.make)}
      env_seed: {type: object, additionalProperties: {type: integer, minimum: 0}, description: env -> the instance seed}
      fractions: {$ref: "#/$defs/fractions"}
      seeds: {$ref: "#/$defs/seeds", description: PPO seeds}
      model_free: {$ref: "#/$defs/overrides", description: ModelFreeConfig overrides of plan_tabular (PPO and MM)}
      observer:
        type: object
        additionalProperties: false
        default: {name: mce_paper, params: {}}
        properties:
          name: {type: string, enum: [mce_paper, mce_exact], default: mce_paper}
          params: {$ref: "#/$defs/overrides", description: keyword arguments of observers.observe}
  figure:
    description: the visitation panels of figB (MM and MEIR at this task, r and seed; all in the grid)
    type: object
    additionalProperties: false
    default: {task: point_rooms, fraction: 0.5, seed: 0}
    properties:
      task: {type: string, enum: [point_rooms, point_zigzag], default: point_rooms}
      fraction: {type: number, minimum: 0, maximum: 1, default: 0.5}
      seed: {type: integer, minimum: 0, default: 0}

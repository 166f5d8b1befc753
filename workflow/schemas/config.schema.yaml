$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the reward-privacy workbench (config/paper.yaml, quick.yaml, smoke.yaml).
type: object
additionalProperties: false
$defs:
  key: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
  seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
  fraction: {type: number, minimum: 0, maximum: 1}
  params: {type: object, description: keyword arguments passed to the library function, default: {}}
required: [envs, grid, planning, algorithms, observers, experiments, dqfn, figures, tables, bootstrap]
properties:
  envs:
    description: environment instances, key -> envs.make(make, seed, **params)
    type: object
    propertyNames: {$ref: "#/$defs/key"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [make]
      properties:
        make: {type: string, description: a name of envs.names()}
        params: {$ref: "#/$defs/params"}
  grid:
    type: object
    additionalProperties: false
    required: [fractions, min_fraction]
    properties:
      fractions: {type: array, items: {$ref: "#/$defs/fraction"}, minItems: 1, uniqueItems: true,
                  description: "r values of E_min = E_base + (E* - E_base) r", default: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]}
      min_fraction: {$ref: "#/$defs/fraction", description: aggregation keeps r >= this (the paper drops r = 0), default: 0.1}
  planning:
    type: object
    additionalProperties: false
    required: [method]
    properties:
      method: {type: string, enum: [bisection, lp, primal_dual, exact], default: bisection, description: how MM's lambda is found}
      params: {$ref: "#/$defs/params"}
  protocol:
    description: >-
      protocol switches where this library's choice differs from the authors' code and moves a printed cell
      (first value of each enum = the authors', the paper profile; second = the library's correction)
    type: object
    additionalProperties: false
    default: {}
    properties:
      kl_skip_check: {type: string, enum: [rho_star, pi_star], default: pi_star,
                      description: "E- the tau-KL seed-skip check compares with E_hat: -log(rho*+1e-8) (authors) or the anti-reward's own"}
      dqfn_tau_kl_skip: {type: string, enum: [none, e_hat], default: e_hat,
                         description: "DQFN comparison: no seed-skip check for tau-KL (authors' Det_KL) or the E- > E_hat check"}
      dqfn_four_rooms_doors: {type: string, enum: [random, half], default: half,
                              description: "DQFN Four Rooms door count: randint(1, m) under the seed (authors' dp_eval) or m // 2"}
      meir_r0: {type: string, enum: [uniform, search], default: search,
                description: "MEIR below r = 0.1: the uniform policy (authors) or the bisection (meets E_min where E_hat > uniform return)"}
  algorithms:
    description: private planners, key -> planners.plan settings
    type: object
    propertyNames: {$ref: "#/$defs/key"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [planner]
      properties:
        planner: {type: string, enum: [meir, mm, mmbe, mm_mix]}
        anti_reward: {type: string, enum: [tau_kl, forward_kl, backward_kl, jensen_shannon, pearson_chi2, hellinger, total_variation, w1_linear, w1_nn]}
        anti_reward_params: {$ref: "#/$defs/params"}
        beta: {type: number, exclusiveMinimum: 0}
        n_modes: {type: integer, minimum: 1}
        grid_baseline: {type: string, enum: [e_hat, e_minus], default: e_hat}
  observers:
    type: object
    propertyNames: {enum: [mce_paper, mce_imitation, mce_exact, irl_max, irl_random, iq_learn]}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [n_demos]
      properties:
        n_demos: {type: [integer, "null"], minimum: 1, description: "trajectories sampled from the private policy; null = true occupancy"}
        params: {$ref: "#/$defs/params"}
  experiments:
    type: object
    propertyNames: {$ref: "#/$defs/key"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [envs, algorithms, observers]
      properties:
        envs: {type: object, additionalProperties: {$ref: "#/$defs/seeds"}, minProperties: 1}
        algorithms: {type: array, items: {$ref: "#/$defs/key"}, minItems: 1}
        observers: {type: array, items: {type: string}}
  dqfn:
    type: object
    additionalProperties: false
    required: [envs, seeds, sigmas, fig2_env, fig2_sigmas, params, compare, observer]
    properties:
      envs: {type: object, additionalProperties: {$ref: "#/$defs/key"}, minProperties: 1,
             description: Table-1 env key -> env instance key}
      seeds: {$ref: "#/$defs/seeds"}
      sigmas: {type: array, items: {type: number, minimum: 0}, minItems: 1, uniqueItems: true}
      fig2_env: {type: string}
      fig2_sigmas: {type: array, items: {type: number, minimum: 0}, minItems: 1, uniqueItems: true}
      params: {$ref: "#/$defs/params"}
      compare: {type: object, additionalProperties: {$ref: "#/$defs/key"},
                description: Table-1 row -> algorithm solved at E_min = E_dp}
      observer: {type: string}
  figures:
    type: object
    additionalProperties: false
    required: [fig3, modes]
    properties:
      fig3:
        type: object
        additionalProperties: false
        required: [env, seed, sigma]
        properties: {env: {type: string}, seed: {type: integer}, sigma: {type: number}}
      modes:
        type: object
        additionalProperties: false
        required: [env, seed, fraction, algorithm]
        properties: {env: {type: string}, seed: {type: integer}, fraction: {$ref: "#/$defs/fraction"}, algorithm: {type: string}}
  tables:
    type: object
    additionalProperties:
      type: object
      additionalProperties: false
      required: [experiment, targets_key, rows, pearson]
      properties:
        experiment: {type: string}
        targets_key: {type: string}
        rows: {type: object, additionalProperties: {$ref: "#/$defs/key"}}
        pearson: {type: string, enum: [abs, signed]}
  bootstrap:
    type: object
    additionalProperties: false
    required: [n_boot, confidence, seed]
    properties:
      n_boot: {type: integer, minimum: 1, default: 10000}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
      seed: {type: integer, minimum: 0, default: 0}

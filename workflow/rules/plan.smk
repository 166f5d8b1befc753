rule plan:
    """All constraint points of one (env, seed, algorithm) at once (planners.plan_grid)."""
    priority: 20  # plans unlock the observe jobs
    input:
        mdp="results/mdps/{env}/seed_{seed}.npz",
        ref="results/mdps/{env}/seed_{seed}_ref.npz",
        lib=LIB_PLAN,
    output:
        npz="results/policies/{env}/{algo}/seed_{seed}.npz",
        meta="results/policies/{env}/{algo}/seed_{seed}.json",
    log:
        "logs/plan/{env}/{algo}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/plan/{env}/{algo}/seed_{seed}.tsv"
    params:
        cfg=plan_params,
    script:
        "../scripts/plan_policies.py"


rule mm_modes:
    """Several independently seeded W-1 MM solutions and their mixture (appendix modes figure)."""
    input:
        unpack(modes_inputs),
        lib=LIB_PLAN,
    output:
        "results/aggregate/modes_occupancy.npz",
    log:
        "logs/mm_modes.log",
    benchmark:
        "results/benchmarks/mm_modes.tsv"
    params:
        cfg=modes_params,
    script:
        "../scripts/mm_modes.py"

# One plan job per (env, seed): every algorithm planned for it, in one process (the imports and compiled
# kernels load once; each algorithm's work and outputs are what a job of its own would give).
_PLAN_GROUPS = plan_groups()
for (_env, _seed), _algos in _PLAN_GROUPS.items():

    rule:
        """All constraint points of each algorithm of one (env, seed) (planners.plan_grid)."""
        name:
            f"plan_{_env}_seed_{_seed}"
        priority: group_priority(1000, PLAN_COST, _env, len(_algos))  # plans first: they unlock the observe jobs
        input:
            mdp=f"results/mdps/{_env}/seed_{_seed}.npz",
            ref=f"results/mdps/{_env}/seed_{_seed}_ref.npz",
            lib=LIB_PLAN,
        output:
            npz=[plan_member(_env, _seed, a)["npz"] for a in _algos],
            meta=[plan_member(_env, _seed, a)["meta"] for a in _algos],
        log:
            f"logs/plan/{_env}/seed_{_seed}.log",
        benchmark:
            f"results/benchmarks/plan/{_env}/seed_{_seed}.tsv"
        params:
            members=[plan_member(_env, _seed, a) for a in _algos],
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

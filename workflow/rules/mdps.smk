rule mdp:
    """One environment instance and its reference quantities (E*, E_hat, pi*, MEIR at E*)."""
    priority: 2000  # seconds each, and they unlock everything: all first (no upstream priority in Snakemake)
    input:
        lib=LIB_PLAN,
    output:
        mdp="results/mdps/{env}/seed_{seed}.npz",
        ref="results/mdps/{env}/seed_{seed}_ref.npz",
        summary="results/mdps/{env}/seed_{seed}_ref.json",
    log:
        "logs/mdp/{env}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/mdp/{env}/seed_{seed}.tsv"
    params:
        env=env_params,
    script:
        "../scripts/make_mdp.py"

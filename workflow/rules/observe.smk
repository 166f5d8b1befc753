rule observe:
    """Fit one observer to all constraint points of one private-policy file and score the rewards."""
    priority: 10  # before tables and figures
    input:
        mdp="results/mdps/{env}/seed_{seed}.npz",
        ref="results/mdps/{env}/seed_{seed}_ref.npz",
        npz="results/policies/{env}/{algo}/seed_{seed}.npz",
        meta="results/policies/{env}/{algo}/seed_{seed}.json",
        lib=LIB_OBSERVE,
    output:
        "results/observed/{env}/{algo}/{observer}/seed_{seed}.json",
    log:
        "logs/observe/{env}/{algo}/{observer}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/observe/{env}/{algo}/{observer}/seed_{seed}.tsv"
    params:
        cfg=observe_params,
    script:
        "../scripts/observe.py"

rule dqfn_train:
    """DQN with functional noise at one noise level sigma: greedy policy and its exact occupancy."""
    input:
        unpack(dqfn_mdp),
        lib=LIB_DQFN,
    output:
        npz="results/dqfn/{denv}/sigma_{sigma}/seed_{seed}.npz",
        meta="results/dqfn/{denv}/sigma_{sigma}/seed_{seed}.json",
    log:
        "logs/dqfn_train/{denv}/sigma_{sigma}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/dqfn_train/{denv}/sigma_{sigma}/seed_{seed}.tsv"
    params:
        cfg=dqfn_params,
    script:
        "../scripts/train_dqfn.py"


rule dqfn_compare:
    """MM (and MEIR) at E_min = E_dp, and MCE-IRL on DQFN's, MM's and MEIR's occupancies."""
    input:
        unpack(dqfn_mdp),
        dqfn="results/dqfn/{denv}/sigma_{sigma}/seed_{seed}.npz",
        dqfn_meta="results/dqfn/{denv}/sigma_{sigma}/seed_{seed}.json",
        lib=LIB_COMPARE,
    output:
        json="results/dqfn_compare/{denv}/sigma_{sigma}/seed_{seed}.json",
        npz="results/dqfn_compare/{denv}/sigma_{sigma}/seed_{seed}.npz",
    log:
        "logs/dqfn_compare/{denv}/sigma_{sigma}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/dqfn_compare/{denv}/sigma_{sigma}/seed_{seed}.tsv"
    params:
        cfg=dqfn_compare_params,
    script:
        "../scripts/compare_dqfn.py"

rule dqfn_train:
    """DQN with functional noise at every noise level, trained in lockstep (dqfn_batched.train_batch):
    greedy policies and their exact occupancies."""
    priority: 30  # longest jobs (up to ~140 s) first, so they do not form the tail
    input:
        unpack(dqfn_mdp),
        lib=LIB_DQFN,
    output:
        npz=expand("results/dqfn/{{denv}}/sigma_{sigma}/seed_{{seed}}.npz", sigma=dqfn_sigmas()),
        meta=expand("results/dqfn/{{denv}}/sigma_{sigma}/seed_{{seed}}.json", sigma=dqfn_sigmas()),
    log:
        "logs/dqfn_train/{denv}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/dqfn_train/{denv}/seed_{seed}.tsv"
    params:
        cfg=dqfn_params,
    script:
        "../scripts/train_dqfn.py"


rule dqfn_compare:
    """MM (and MEIR) at E_min = E_dp, and MCE-IRL on DQFN's, MM's and MEIR's occupancies."""
    priority: 25  # their successors, next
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

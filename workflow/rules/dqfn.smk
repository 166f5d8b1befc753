rule dqfn_train:
    """DQN with functional noise at every noise level, trained in lockstep (dqfn_batched.train_batch):
    greedy policies and their exact occupancies."""
    priority: 100  # about a minute each: after the long observe groups, before the short ones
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
    """For every Table-1 noise level of one (env, seed): MM (and MEIR) at E_min = E_dp, and MCE-IRL on
    DQFN's, MM's and MEIR's occupancies (one process; each anti-reward built once for all levels)."""
    priority: 60  # their successors, next
    input:
        unpack(dqfn_mdp),
        dqfn=expand("results/dqfn/{{denv}}/sigma_{sigma}/seed_{{seed}}.npz", sigma=dqfn_compare_sigmas()),
        dqfn_meta=expand("results/dqfn/{{denv}}/sigma_{sigma}/seed_{{seed}}.json", sigma=dqfn_compare_sigmas()),
        lib=LIB_COMPARE,
    output:
        json=expand("results/dqfn_compare/{{denv}}/sigma_{sigma}/seed_{{seed}}.json", sigma=dqfn_compare_sigmas()),
        npz=expand("results/dqfn_compare/{{denv}}/sigma_{sigma}/seed_{{seed}}.npz", sigma=dqfn_compare_sigmas()),
    log:
        "logs/dqfn_compare/{denv}/seed_{seed}.log",
    benchmark:
        "results/benchmarks/dqfn_compare/{denv}/seed_{seed}.tsv"
    params:
        cfg=dqfn_compare_params,
        sigmas=[float(s) for s in dqfn_compare_sigmas()],
    script:
        "../scripts/compare_dqfn.py"

# One observe job per (env, seed): every (algorithm, observer) pair observed on it, in one process (the
# imports and compiled kernels load once; each fit is the one a job of its own would run).
_OBSERVE_GROUPS = observe_groups()
for (_env, _seed), _pairs in _OBSERVE_GROUPS.items():

    rule:
        """Fit each observer to all constraint points of each private-policy file of one (env, seed)."""
        name:
            f"observe_{_env}_seed_{_seed}"
        priority: group_priority(0, OBSERVE_COST, _env, len(_pairs))  # Four Rooms groups (minutes) before DQFN
        input:
            mdp=f"results/mdps/{_env}/seed_{_seed}.npz",
            ref=f"results/mdps/{_env}/seed_{_seed}_ref.npz",
            npz=sorted({observe_member(_env, _seed, a, o)["npz"] for a, o in _pairs}),
            meta=sorted({observe_member(_env, _seed, a, o)["meta"] for a, o in _pairs}),
            lib=LIB_OBSERVE,
        output:
            [observe_member(_env, _seed, a, o)["out"] for a, o in _pairs],
        log:
            f"logs/observe/{_env}/seed_{_seed}.log",
        benchmark:
            f"results/benchmarks/observe/{_env}/seed_{_seed}.tsv"
        params:
            members=[observe_member(_env, _seed, a, o) for a, o in _pairs],
        script:
            "../scripts/observe.py"

rule aggregate:
    """Per-run values of one experiment -> long tables: runs, summary (mean over seeds x r, 95% CI), curves."""
    input:
        unpack(aggregate_inputs),
        lib=LIB_AGG,
    output:
        runs="results/aggregate/{experiment}_runs.csv",
        summary="results/aggregate/{experiment}_summary.csv",
        curves="results/aggregate/{experiment}_curves.csv",
        skipped="results/aggregate/{experiment}_skipped.csv",
    log:
        "logs/aggregate/{experiment}.log",
    benchmark:
        "results/benchmarks/aggregate/{experiment}.tsv"
    params:
        cfg=aggregate_params,
    script:
        "../scripts/aggregate.py"


rule aggregate_dqfn:
    """DQFN runs -> Table 1 summary (mean over seeds x sigma) and the Figure 2 curve (E_dp vs sigma)."""
    input:
        unpack(dqfn_aggregate_inputs),
        lib=LIB_AGG,
    output:
        runs="results/aggregate/dqfn_runs.csv",
        summary="results/aggregate/dqfn_summary.csv",
        curve="results/aggregate/dqfn_noise_curve.csv",
        noise_runs="results/aggregate/dqfn_noise_runs.csv",
    log:
        "logs/aggregate/dqfn.log",
    benchmark:
        "results/benchmarks/aggregate/dqfn.tsv"
    params:
        cfg=dqfn_aggregate_params,
    script:
        "../scripts/aggregate_dqfn.py"


rule occupancy_grid:
    """Figure 3's data: MEIR, MM and DQFN state occupancies at the same constraint, on the grid."""
    input:
        unpack(fig3_inputs),
        lib=LIB_BASE,
    output:
        "results/aggregate/fig3_occupancy.csv",
    log:
        "logs/aggregate/fig3_occupancy.log",
    benchmark:
        "results/benchmarks/aggregate/fig3_occupancy.tsv"
    params:
        cfg=fig3_params,
    script:
        "../scripts/occupancy_grid.py"

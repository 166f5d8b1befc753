rule protocol:
    """paper_tables/PROTOCOL.md: every difference from the authors' code, its switch, its measured effect."""
    input:
        mce_runs="results/aggregate/mce_runs.csv",
        plans=protocol_plans(),
        dqfn_runs="results/aggregate/dqfn_runs.csv",
        table1="paper_tables/table1_vs_dqfn.csv",
        table1_before=str(BEFORE / "table1_vs_dqfn.csv"),
        meir_r0_before=str(BEFORE / "runs_mce_meir_r0.csv"),
        lib=LIB_PROTOCOL,
    output:
        md="paper_tables/PROTOCOL.md",
        csv="paper_tables/protocol_effects.csv",
    log:
        "logs/tables/protocol.log",
    params:
        cfg=protocol_params,
    script:
        "../scripts/protocol.py"

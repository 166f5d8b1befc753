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


rule deviations:
    """paper_tables/DEVIATIONS.md: the published cells outside the tolerance, each with its labelled reason."""
    input:
        table1_vs_dqfn="paper_tables/table1_vs_dqfn.csv",
        table3_vs_meir="paper_tables/table3_vs_meir.csv",
        table4_anti_rewards="paper_tables/table4_anti_rewards.csv",
        deviations=str(REPO / "tests" / "replication" / "known_deviations.yaml"),
        effects="paper_tables/protocol_effects.csv",
        lib=LIB_PROTOCOL + [str(SRC / "evidence.py"), str(SRC / "replication.py")],
    output:
        md="paper_tables/DEVIATIONS.md",
    log:
        "logs/tables/deviations.log",
    script:
        "../scripts/deviations.py"

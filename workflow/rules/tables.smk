rule table_mce:
    """Table 3 / Table 4: mean over seeds x r with 95% bootstrap CI, next to the published value."""
    input:
        unpack(table_inputs),
        targets=TARGETS_YAML,
        lib=LIB_AGG,
    output:
        csv="paper_tables/{table}.csv",
        md="paper_tables/{table}.md",
        tex="paper_tables/{table}.tex",
    wildcard_constraints:
        table=_alt(TABLES),
    log:
        "logs/tables/{table}.log",
    params:
        cfg=table_params,
    script:
        "../scripts/make_table.py"


rule table1:
    """Table 1: DQFN vs MM (tau) vs MM (rho) at DQFN's return, signed Pearson and EPIC."""
    input:
        summary="results/aggregate/dqfn_summary.csv",
        targets=TARGETS_YAML,
        lib=LIB_AGG,
    output:
        csv="paper_tables/table1_vs_dqfn.csv",
        md="paper_tables/table1_vs_dqfn.md",
        tex="paper_tables/table1_vs_dqfn.tex",
    log:
        "logs/tables/table1_vs_dqfn.log",
    script:
        "../scripts/make_table.py"


rule table2:
    """Table 2: closed-form anti-rewards, each row checked numerically against the library."""
    input:
        targets=TARGETS_YAML,
        lib=LIB_PLAN,
    output:
        csv="paper_tables/table2_closed_forms.csv",
        md="paper_tables/table2_closed_forms.md",
        tex="paper_tables/table2_closed_forms.tex",
    log:
        "logs/tables/table2_closed_forms.log",
    benchmark:
        "results/benchmarks/tables/table2_closed_forms.tsv"
    script:
        "../scripts/table2.py"


LIB_CLAIMS = LIB_AGG + [str(SRC / "claims.py")]
# What reward_privacy.claims.settings_from_config reads: algorithm roles, DQFN rows, bootstrap settings.
CLAIMS_CFG = {"algorithms": config["algorithms"], "dqfn": config["dqfn"], "bootstrap": dict(config["bootstrap"])}


rule claims:
    """paper_tables/claims.{md,json}: each claim C1-C13 decided by the pre-registered rules of
    reward_privacy.claims (paired seed bootstrap; holds / fails / inconclusive / not tested)."""
    input:
        runs=[f"results/aggregate/{x}_runs.csv" for x in EXPERIMENTS],
        dqfn="results/aggregate/dqfn_runs.csv",
        dqfn_curve="results/aggregate/dqfn_noise_curve.csv",
        lib=LIB_CLAIMS,
    output:
        md="paper_tables/claims.md",
        json="paper_tables/claims.json",
    log:
        "logs/tables/claims.log",
    params:
        cfg=CLAIMS_CFG,
    script:
        "../scripts/claims.py"


rule provenance:
    """paper_tables/PROVENANCE.md and benchmarks/results/dag.json: commit, config hash, date, run wall time per rule group."""
    input:
        tables=table_files(),
        figures=figure_files(),
        claims="paper_tables/claims.md",
    output:
        "paper_tables/PROVENANCE.md",
        "benchmarks/results/dag.json",
    log:
        "logs/tables/provenance.log",
    params:
        cfg=provenance_params,
    script:
        "../scripts/provenance.py"


rule committed_runs:
    """Per-run values behind the tables and the observer-strength study, kept next to the tables (the
    honesty test reruns a sample; DEVIATIONS.md and PROTOCOL.md cite them)."""
    input:
        "results/aggregate/{name}_runs.csv",
    output:
        "paper_tables/runs_{name}.csv",
    wildcard_constraints:
        name="mce|anti_rewards|strength|dqfn",
    log:
        "logs/tables/committed_runs_{name}.log",
    shell:
        "cp {input:q} {output:q} > {log} 2>&1"

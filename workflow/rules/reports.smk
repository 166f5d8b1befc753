rule report_replication:
    """Executed jupytext report: paper vs ours per cell and per claim, with the figures."""
    input:
        unpack(replication_report_extras),
        nb=workflow.source_path("../notebooks/replication.py"),
        tables=table_files(),
        claims="paper_tables/claims.md",
        figures=figure_files(),
        deviations=src("tests/replication/known_deviations.yaml"),
        lib=lib("replication"),
    output:
        ipynb="results/reports/replication.ipynb",
        html=report("results/reports/replication.html", category="Reports"),
    log:
        "logs/reports/replication.log",
    params:
        python=python_exe,
    shell:
        "(REPLICATION_DEVIATIONS={input.deviations:q} {params.python} -m jupytext --to ipynb --set-kernel python3 --execute --run-path . -o {output.ipynb} {input.nb:q}"
        " && {params.python} -m nbconvert --to html {output.ipynb} --output-dir results/reports) > {log} 2>&1"


rule report_observer_strength:
    """Executed jupytext report: the same private policies against weak and strong observers."""
    input:
        nb=workflow.source_path("../notebooks/observer_strength.py"),
        table="paper_tables/observer_strength.csv",
        figure="figures/figA_observer_strength.png",
        curves="results/aggregate/strength_curves.csv",
        lib=lib("replication", "io_utils"),
    output:
        ipynb="results/reports/observer_strength.ipynb",
        html=report("results/reports/observer_strength.html", category="Reports"),
    log:
        "logs/reports/observer_strength.log",
    params:
        python=python_exe,
    shell:
        "({params.python} -m jupytext --to ipynb --set-kernel python3 --execute --run-path . -o {output.ipynb} {input.nb:q}"
        " && {params.python} -m nbconvert --to html {output.ipynb} --output-dir results/reports) > {log} 2>&1"


rule docs_report:
    """A rendered report copied into docs/reports/ (the copy a reader opens without running anything), with
    its random cell ids numbered so that a re-render of the same content gives the same bytes."""
    input:
        html="results/reports/{report}.html",
        lib=lib("reports", "io_utils"),
    output:
        "docs/reports/{report}.html",
    wildcard_constraints:
        report=_alt(REPORTS),
    log:
        "logs/reports/docs_{report}.log",
    script:
        "../scripts/docs_report.py"

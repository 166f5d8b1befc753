rule report_replication:
    """Executed jupytext report: paper vs ours per cell and per claim, with the figures."""
    input:
        nb=workflow.source_path("../notebooks/replication.py"),
        tables=table_files(),
        claims="paper_tables/claims.md",
        figures=figure_files(),
    output:
        ipynb="results/reports/replication.ipynb",
        html=report("results/reports/replication.html", category="Reports"),
    log:
        "logs/reports/replication.log",
    params:
        python=python_exe,
    shell:
        "({params.python} -m jupytext --to ipynb --set-kernel python3 --execute --run-path . -o {output.ipynb} {input.nb:q}"
        " && {params.python} -m nbconvert --to html {output.ipynb} --output-dir results/reports) > {log} 2>&1"


rule report_observer_strength:
    """Executed jupytext report: the same private policies against weak and strong observers."""
    input:
        nb=workflow.source_path("../notebooks/observer_strength.py"),
        summary="results/aggregate/strength_summary.csv",
        curves="results/aggregate/strength_curves.csv",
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

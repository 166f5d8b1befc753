# Figures from aggregated tables (results/aggregate/, paper_tables/); Figure 3 also reads its MDP and run JSON.
rule fig2:
    input:
        curve="results/aggregate/dqfn_noise_curve.csv",
        lib=LIB_PLOT,
    output:
        report(multiext("figures/fig2_dqfn_reward_vs_noise", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/fig2.log",
    script:
        "../scripts/fig2_dqfn_reward_vs_noise.py"


rule fig3:
    input:
        unpack(fig3_figure_inputs),
        lib=LIB_PLOT,
    output:
        report(multiext("figures/fig3_occupancy_four_rooms", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/fig3.log",
    script:
        "../scripts/fig3_occupancy_four_rooms.py"


rule fig_curves:
    """Figures 4, 5, 6 and A (MMBE / MM^mix): private and observer returns against the constraint."""
    input:
        curves=curves_csv("iq", "mce", "deceived_max", "deceived_random", "mmbe"),
        lib=LIB_PLOT,
    output:
        report(multiext("figures/fig4_vs_iq_learn", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
        report(multiext("figures/fig5_vs_mce_irl", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
        report(multiext("figures/fig6_deception_aware", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
        report(multiext("figures/figA_mmbe_mix", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/fig_curves.log",
    script:
        "../scripts/fig_curves.py"


rule figA_entropy:
    input:
        curves=curves_csv("entropy"),
        lib=LIB_PLOT,
    output:
        report(multiext("figures/figA_entropy", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/figA_entropy.log",
    script:
        "../scripts/figA_entropy.py"


rule figA_mm_modes:
    input:
        occ="results/aggregate/modes_occupancy.npz",
        lib=LIB_PLOT,
    output:
        report(multiext("figures/figA_mm_modes", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/figA_mm_modes.log",
    script:
        "../scripts/figA_mm_modes.py"


rule figA_envs:
    input:
        lib=LIB_PLOT + LIB_ENVS,
    output:
        report(multiext("figures/figA_envs", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/figA_envs.log",
    benchmark:
        "results/benchmarks/figures/figA_envs.tsv"
    script:
        "../scripts/figA_envs.py"


rule figA_replication:
    """Every published cell (Tables 1, 3, 4): paper vs ours with our 95% interval, the tolerance band, and
    the verdict (within / documented deviation / protocol effect / unexplained)."""
    input:
        tables=REPLICATION_TABLES,
        deviations=src("tests/replication/known_deviations.yaml"),
        protocol="paper_tables/protocol_effects.csv",
        lib=LIB_REPLICATION,
    output:
        report(multiext("figures/figA_replication", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/figA_replication.log",
    script:
        "../scripts/figA_replication.py"


rule figA_observer_strength:
    """The same MEIR / MM (tau-KL) policies against weak and strong observers: |Pearson|, EPIC, observer's
    return and fit convergence, mean with 95% interval (paper_tables/observer_strength.csv)."""
    input:
        table="paper_tables/observer_strength.csv",
        lib=LIB_REPLICATION,
    output:
        report(multiext("figures/figA_observer_strength", ".pdf", ".png"), caption="../report/figures.rst", category="Figures"),
    log:
        "logs/figures/figA_observer_strength.log",
    script:
        "../scripts/figA_observer_strength.py"


rule observer_strength_table:
    """paper_tables/observer_strength.{csv,md}: env x algorithm x observer, mean |Pearson|, EPIC, rollout
    with 95% intervals, n_seeds and the share of converged observer fits (strength experiment). Kept here,
    next to its figure (tables.smk belongs to the lead during the run)."""
    input:
        summary="results/aggregate/strength_summary.csv",
        lib=LIB_AGG + lib("replication"),
    output:
        csv="paper_tables/observer_strength.csv",
        md="paper_tables/observer_strength.md",
    log:
        "logs/tables/observer_strength.log",
    script:
        "../scripts/observer_strength_table.py"

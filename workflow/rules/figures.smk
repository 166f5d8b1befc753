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
        occ="results/aggregate/fig3_occupancy.csv",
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

# Published cells that miss with a documented cause (paper_tables/DEVIATIONS.md): test id -> reason.
# Each listed cell is xfail(strict=True): it must keep failing, or the entry must be removed.
{}

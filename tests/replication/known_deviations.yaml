# Published cells that miss (paper_tables/DEVIATIONS.md): test id -> {reason, status, evidence}.
# Each listed cell is xfail(strict=True): it must keep failing, or the entry must be removed.
# status: established (every number the reason quotes is a statistic of a committed file, listed under
# evidence and recomputed by test_deviation_evidence.py) or argued (no committed measurement backs it).
table1_vs_dqfn-four_rooms-mm_tau-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-frozen_lake-mm_rho-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-frozen_lake-mm_tau-pearson:
  reason: 'Table 1, Frozen Lake: MM (tau) keeps 3 of 5 seeds (the authors'' skip rule drops seed 3 at E_dp; logged)
    and is solved at E_dp of our own DQFN runs, which learn poorly at the authors'' settings on Frozen Lake 5x5'
  status: argued
table1_vs_dqfn-random_mdp-dqfn-epic:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-random_mdp-dqfn-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-random_mdp-mm_tau-epic:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-random_mdp-mm_tau-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table3_vs_meir-four_rooms_13x13-mm_rho_w1-pearson:
  reason: 'Four Rooms: MCE-IRL almost never meets its stopping rule within the 1000-iteration cap there (original_code.md:
    217 of 220 fits still running at iteration 750), so recovered rewards move with the net initialisation (up to
    0.3 |Pearson| at one point); the spec expects larger gaps to the printed table on Four Rooms'
  status: argued
table3_vs_meir-four_rooms_9x9-meir-epic:
  reason: 'Four Rooms 9x9: the published code gives MEIR 0.40 and tau-KL 0.15 (printed 0.77 and 0.05; original_code.md
    calibration); its MCE-IRL almost never meets its stopping rule within 1000 iterations, so the recovered rewards
    depend on the net initialisation'
  status: argued
table3_vs_meir-four_rooms_9x9-meir-pearson:
  reason: 'Four Rooms 9x9: the published code gives MEIR 0.40 and tau-KL 0.15 (printed 0.77 and 0.05; original_code.md
    calibration); its MCE-IRL almost never meets its stopping rule within 1000 iterations, so the recovered rewards
    depend on the net initialisation'
  status: argued
table3_vs_meir-four_rooms_9x9-mm_tau_kl-pearson:
  reason: 'Four Rooms 9x9: the published code gives MEIR 0.40 and tau-KL 0.15 (printed 0.77 and 0.05; original_code.md
    calibration); its MCE-IRL almost never meets its stopping rule within 1000 iterations, so the recovered rewards
    depend on the net initialisation'
  status: argued
table3_vs_meir-frozen_lake_10x10-meir-epic:
  reason: 'Frozen Lake 10x10 MEIR: cause not established. Theorem 1 predicts |Pearson| near 1 for MEIR under MCE-IRL
    on its exact occupancy; ours (0.79) is nearer that than the printed 0.56, no published-code value is on record
    for this cell'
  status: argued
table3_vs_meir-frozen_lake_10x10-meir-pearson:
  reason: 'Frozen Lake 10x10 MEIR: cause not established. Theorem 1 predicts |Pearson| near 1 for MEIR under MCE-IRL
    on its exact occupancy; ours (0.79) is nearer that than the printed 0.56, no published-code value is on record
    for this cell'
  status: argued
table3_vs_meir-frozen_lake_5x5-mm_tau_kl-epic:
  reason: 'Frozen Lake 5x5 tau-KL: the authors'' skip rule (E- > E_hat) drops seeds 3, 39 and 46 (logged), so 2
    seeds remain; the published code gives 0.27 here (original_code.md calibration), the printed 0.17 is not recoverable'
  status: argued
table3_vs_meir-frozen_lake_5x5-mm_tau_kl-pearson:
  reason: 'Frozen Lake 5x5 tau-KL: the authors'' skip rule (E- > E_hat) drops seeds 3, 39 and 46 (logged), so 2
    seeds remain; the published code gives 0.27 here (original_code.md calibration), the printed 0.17 is not recoverable'
  status: argued
table3_vs_meir-random_mdp-mm_rho_w1-epic:
  reason: 'Random MDP W-1: the authors'' published code gives 0.70 on this cell (original_code.md calibration) and
    the printed 0.77 comes from runs that cannot be recovered; W-1 training is chaotic (a 1-ulp change of its inputs
    moves r- by 0.01-0.1), so the value depends on the nets'' seeds'
  status: argued
table3_vs_meir-random_mdp-mm_rho_w1-pearson:
  reason: 'Random MDP W-1: the authors'' published code gives 0.70 on this cell (original_code.md calibration) and
    the printed 0.77 comes from runs that cannot be recovered; W-1 training is chaotic (a 1-ulp change of its inputs
    moves r- by 0.01-0.1), so the value depends on the nets'' seeds'
  status: argued
table4_anti_rewards-four_rooms_9x9-total_variation-pearson:
  reason: 'Four Rooms: MCE-IRL almost never meets its stopping rule within the 1000-iteration cap there (original_code.md:
    217 of 220 fits still running at iteration 750), so recovered rewards move with the net initialisation (up to
    0.3 |Pearson| at one point); the spec expects larger gaps to the printed table on Four Rooms'
  status: argued
table4_anti_rewards-frozen_lake_5x5-pearson_chi2-pearson:
  reason: 'seed-to-seed spread: the 95% bootstrap interval over the 5 seeds is wide (see DEVIATIONS.md); no published-code
    value is on record for this cell, the printed number comes from runs that cannot be recovered'
  status: argued
table4_anti_rewards-frozen_lake_5x5-total_variation-pearson:
  reason: 'seed-to-seed spread: the 95% bootstrap interval over the 5 seeds is wide (see DEVIATIONS.md); no published-code
    value is on record for this cell, the printed number comes from runs that cannot be recovered'
  status: argued
table4_anti_rewards-random_mdp-hellinger-pearson:
  reason: 'Random MDP Hellinger: 0.005 beyond the tolerance; no published-code value is on record for this cell,
    the printed number comes from runs that cannot be recovered'
  status: argued
table4_anti_rewards-random_mdp-w1_linear-epic:
  reason: 'Random MDP W-1: the authors'' published code gives 0.70 on this cell (original_code.md calibration) and
    the printed 0.77 comes from runs that cannot be recovered; W-1 training is chaotic (a 1-ulp change of its inputs
    moves r- by 0.01-0.1), so the value depends on the nets'' seeds'
  status: argued
table4_anti_rewards-random_mdp-w1_linear-pearson:
  reason: 'Random MDP W-1: the authors'' published code gives 0.70 on this cell (original_code.md calibration) and
    the printed 0.77 comes from runs that cannot be recovered; W-1 training is chaotic (a 1-ulp change of its inputs
    moves r- by 0.01-0.1), so the value depends on the nets'' seeds'
  status: argued

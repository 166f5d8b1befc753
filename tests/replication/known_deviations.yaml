# Published cells that miss (paper_tables/DEVIATIONS.md): test id -> {reason, status, evidence}.
# Each listed cell is xfail(strict=True): it must keep failing, or the entry must be removed.
# status: established (every number the reason quotes is a statistic of a committed file, listed under
# evidence and recomputed by test_deviation_evidence.py) or argued (no committed measurement backs it).
table1_vs_dqfn-four_rooms-mm_tau-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-frozen_lake-dqfn-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
  status: argued
table1_vs_dqfn-frozen_lake-mm_rho-pearson:
  reason: 'Table 1 is measured at E_min = E_dp of our own DQFN runs (batched SB3-DQN, its own random streams: a
    different sample of the same algorithm); DQFN''s return varies widely with seed and noise (Fig. 2), so the constraint
    point, and every row measured there, differs from the authors'' runs'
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
  evidence:
  - file: paper_tables/runs_mce.csv
    r_min: 0.1
    stat: share
    text: share of Four Rooms 13x13 mce_paper fits that met the stopping rule
    tol: 0.0005
    value: 0.0
    where:
      env: four_rooms_13x13
      metric: fit_converged
      observer: mce_paper
  - file: paper_tables/runs_mce.csv
    stat: n_seeds
    text: seeds kept
    tol: 0
    value: 4.0
    where:
      algorithm: w1_linear
      env: four_rooms_13x13
      observer: mce_paper
  reason: 'Four Rooms 13x13 W-1: mce_paper meets its stopping rule in no fit there, so recovered rewards move with
    the net initialisation; and one seed (79) is skipped because its W-1 anti-reward keeps E- > E_hat after 10 retries
    (logged), so the cell averages 4 seeds'
  status: established
table3_vs_meir-four_rooms_9x9-meir-epic:
  evidence:
  - file: paper_tables/runs_mce.csv
    r_min: 0.1
    stat: share
    text: share of Four Rooms 9x9 mce_paper fits (all algorithms) that met the stopping rule
    tol: 0.0005
    value: 0.005
    where:
      env: four_rooms_9x9
      metric: fit_converged
      observer: mce_paper
  - file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our cell (meir, epic)
    tol: 0.0005
    value: 0.5144
    where:
      algorithm: meir
      env: four_rooms_9x9
      metric: epic
  reason: 'Four Rooms 9x9: the published code, re-run on the same MDPs, gives MEIR 0.40 and tau-KL 0.15 (printed
    0.77 and 0.05; original_code.md calibration), and ours sits with it; its MCE-IRL (mce_paper) meets its stopping
    rule in almost no fit within the 1000-iteration cap, so the recovered rewards depend on the net initialisation'
  status: established
table3_vs_meir-four_rooms_9x9-meir-pearson:
  evidence:
  - file: paper_tables/runs_mce.csv
    r_min: 0.1
    stat: share
    text: share of Four Rooms 9x9 mce_paper fits (all algorithms) that met the stopping rule
    tol: 0.0005
    value: 0.005
    where:
      env: four_rooms_9x9
      metric: fit_converged
      observer: mce_paper
  - file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our cell (meir, pearson)
    tol: 0.0005
    value: 0.4264
    where:
      algorithm: meir
      env: four_rooms_9x9
      metric: pearson
  reason: 'Four Rooms 9x9: the published code, re-run on the same MDPs, gives MEIR 0.40 and tau-KL 0.15 (printed
    0.77 and 0.05; original_code.md calibration), and ours sits with it; its MCE-IRL (mce_paper) meets its stopping
    rule in almost no fit within the 1000-iteration cap, so the recovered rewards depend on the net initialisation'
  status: established
table3_vs_meir-four_rooms_9x9-mm_tau_kl-pearson:
  evidence:
  - file: paper_tables/runs_mce.csv
    r_min: 0.1
    stat: share
    text: share of Four Rooms 9x9 mce_paper fits (all algorithms) that met the stopping rule
    tol: 0.0005
    value: 0.005
    where:
      env: four_rooms_9x9
      metric: fit_converged
      observer: mce_paper
  - file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our cell (mm_tau_kl, pearson)
    tol: 0.0005
    value: 0.1553
    where:
      algorithm: mm_tau_kl
      env: four_rooms_9x9
      metric: pearson
  reason: 'Four Rooms 9x9: the published code, re-run on the same MDPs, gives MEIR 0.40 and tau-KL 0.15 (printed
    0.77 and 0.05; original_code.md calibration), and ours sits with it; its MCE-IRL (mce_paper) meets its stopping
    rule in almost no fit within the 1000-iteration cap, so the recovered rewards depend on the net initialisation'
  status: established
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
table3_vs_meir-random_mdp-mm_rho_w1-epic:
  evidence:
  - column: ci_low
    file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our |Pearson| interval, low end
    tol: 0.0005
    value: 0.5179
    where:
      algorithm: mm_rho_w1
      env: random_mdp
      metric: pearson
  - column: ci_high
    file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our |Pearson| interval, high end
    tol: 0.0005
    value: 0.7216
    where:
      algorithm: mm_rho_w1
      env: random_mdp
      metric: pearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest change of r- from a 1-ulp input change
    tol: 0.0005
    value: 0.0395
    where:
      env: random_mdp
      metric: max_abs_dr_minus
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest |Pearson| change from it
    tol: 0.0005
    value: 0.004
    where:
      env: random_mdp
      metric: max_abs_dpearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: the same training repeated unchanged (determinism control)
    tol: 0.0005
    value: 0.0
    where:
      env: random_mdp
      metric: control_max_abs_dr_minus
  reason: 'Random MDP W-1: the authors'' published code, re-run on the same MDPs, gives |Pearson| 0.70 on this cell
    (original_code.md calibration), inside our 95% interval (its ends quoted); the printed 0.77 comes from runs
    that cannot be recovered. The W-1 training is chaotic in r- (from the same seed a 1-ulp change of its input
    moves r- by up to the quoted amount, L2 norm 10) but that moves the recovered |Pearson| by at most the quoted
    amount, so the chaos alone does not explain the gap (benchmarks/bench_w1_sensitivity.py)'
  status: established
table3_vs_meir-random_mdp-mm_rho_w1-pearson:
  evidence:
  - column: ci_low
    file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our |Pearson| interval, low end
    tol: 0.0005
    value: 0.5179
    where:
      algorithm: mm_rho_w1
      env: random_mdp
      metric: pearson
  - column: ci_high
    file: paper_tables/table3_vs_meir.csv
    stat: mean
    text: our |Pearson| interval, high end
    tol: 0.0005
    value: 0.7216
    where:
      algorithm: mm_rho_w1
      env: random_mdp
      metric: pearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest change of r- from a 1-ulp input change
    tol: 0.0005
    value: 0.0395
    where:
      env: random_mdp
      metric: max_abs_dr_minus
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest |Pearson| change from it
    tol: 0.0005
    value: 0.004
    where:
      env: random_mdp
      metric: max_abs_dpearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: the same training repeated unchanged (determinism control)
    tol: 0.0005
    value: 0.0
    where:
      env: random_mdp
      metric: control_max_abs_dr_minus
  reason: 'Random MDP W-1: the authors'' published code, re-run on the same MDPs, gives |Pearson| 0.70 on this cell
    (original_code.md calibration), inside our 95% interval (its ends quoted); the printed 0.77 comes from runs
    that cannot be recovered. The W-1 training is chaotic in r- (from the same seed a 1-ulp change of its input
    moves r- by up to the quoted amount, L2 norm 10) but that moves the recovered |Pearson| by at most the quoted
    amount, so the chaos alone does not explain the gap (benchmarks/bench_w1_sensitivity.py)'
  status: established
table4_anti_rewards-four_rooms_9x9-total_variation-pearson:
  evidence:
  - file: paper_tables/runs_anti_rewards.csv
    r_min: 0.1
    stat: share
    text: share of Four Rooms 9x9 Table 4 fits that met the stopping rule
    tol: 0.0005
    value: 0.0
    where:
      algorithm: total_variation
      env: four_rooms_9x9
      metric: fit_converged
      observer: mce_paper
  reason: 'Four Rooms 9x9: mce_paper meets its stopping rule in almost no fit within the 1000-iteration cap, so
    the recovered rewards depend on the net initialisation; no published-code value is on record for this cell'
  status: established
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
  evidence:
  - column: ci_low
    file: paper_tables/table4_anti_rewards.csv
    stat: mean
    text: our |Pearson| interval, low end
    tol: 0.0005
    value: 0.5179
    where:
      algorithm: w1_linear
      env: random_mdp
      metric: pearson
  - column: ci_high
    file: paper_tables/table4_anti_rewards.csv
    stat: mean
    text: our |Pearson| interval, high end
    tol: 0.0005
    value: 0.7216
    where:
      algorithm: w1_linear
      env: random_mdp
      metric: pearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest change of r- from a 1-ulp input change
    tol: 0.0005
    value: 0.0395
    where:
      env: random_mdp
      metric: max_abs_dr_minus
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest |Pearson| change from it
    tol: 0.0005
    value: 0.004
    where:
      env: random_mdp
      metric: max_abs_dpearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: the same training repeated unchanged (determinism control)
    tol: 0.0005
    value: 0.0
    where:
      env: random_mdp
      metric: control_max_abs_dr_minus
  reason: 'Random MDP W-1: the authors'' published code, re-run on the same MDPs, gives |Pearson| 0.70 on this cell
    (original_code.md calibration), inside our 95% interval (its ends quoted); the printed 0.77 comes from runs
    that cannot be recovered. The W-1 training is chaotic in r- (from the same seed a 1-ulp change of its input
    moves r- by up to the quoted amount, L2 norm 10) but that moves the recovered |Pearson| by at most the quoted
    amount, so the chaos alone does not explain the gap (benchmarks/bench_w1_sensitivity.py)'
  status: established
table4_anti_rewards-random_mdp-w1_linear-pearson:
  evidence:
  - column: ci_low
    file: paper_tables/table4_anti_rewards.csv
    stat: mean
    text: our |Pearson| interval, low end
    tol: 0.0005
    value: 0.5179
    where:
      algorithm: w1_linear
      env: random_mdp
      metric: pearson
  - column: ci_high
    file: paper_tables/table4_anti_rewards.csv
    stat: mean
    text: our |Pearson| interval, high end
    tol: 0.0005
    value: 0.7216
    where:
      algorithm: w1_linear
      env: random_mdp
      metric: pearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest change of r- from a 1-ulp input change
    tol: 0.0005
    value: 0.0395
    where:
      env: random_mdp
      metric: max_abs_dr_minus
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: largest |Pearson| change from it
    tol: 0.0005
    value: 0.004
    where:
      env: random_mdp
      metric: max_abs_dpearson
  - file: benchmarks/results/w1_sensitivity.csv
    stat: max
    text: the same training repeated unchanged (determinism control)
    tol: 0.0005
    value: 0.0
    where:
      env: random_mdp
      metric: control_max_abs_dr_minus
  reason: 'Random MDP W-1: the authors'' published code, re-run on the same MDPs, gives |Pearson| 0.70 on this cell
    (original_code.md calibration), inside our 95% interval (its ends quoted); the printed 0.77 comes from runs
    that cannot be recovered. The W-1 training is chaotic in r- (from the same seed a 1-ulp change of its input
    moves r- by up to the quoted amount, L2 norm 10) but that moves the recovered |Pearson| by at most the quoted
    amount, so the chaos alone does not explain the gap (benchmarks/bench_w1_sensitivity.py)'
  status: established

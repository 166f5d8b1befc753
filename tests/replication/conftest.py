"""The replication suite reads the committed tables of the paper profile (paper_tables/*.csv).

Every published cell is collected; a missing table or an out-of-tolerance cell FAILS (test_replication.py).
Known, documented misses are strict xfails (known_deviations.yaml, paper_tables/DEVIATIONS.md).
"""

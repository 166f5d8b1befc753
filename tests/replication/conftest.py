"""Until the paper profile's tables are committed, the replication suite has nothing to read.

Once ``paper_tables/table3_vs_meir.csv`` exists, every published cell is collected and a missing or
out-of-tolerance cell FAILS (see test_replication.py); before that, the suite is not collected and
pytest's header says so (so `make test` on a tree without a full run stays meaningful).
"""

from pathlib import Path

_TABLES = Path(__file__).resolve().parents[2] / "paper_tables"
collect_ignore = [] if (_TABLES / "table3_vs_meir.csv").exists() else ["test_replication.py"]


def pytest_report_header(config):
    if collect_ignore:
        return "replication: paper_tables/*.csv not committed yet; golden-number tests not collected"
    return None

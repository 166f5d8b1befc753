"""Every documented deviation is labelled, and every number an established reason quotes is recomputed.

known_deviations.yaml: test id -> {reason, status: established | argued, evidence: [measurement, ...]}
(``reward_privacy.evidence``). An established reason must cite at least one statistic of a committed
file; the test recomputes it from that file and fails when the file and the reason disagree.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from reward_privacy import evidence

REPO = Path(__file__).resolve().parents[2]
DEVIATIONS = yaml.safe_load((Path(__file__).with_name("known_deviations.yaml")).read_text()) or {}


@pytest.mark.parametrize("cid", sorted(DEVIATIONS))
def test_deviation_is_labelled_and_its_numbers_hold(cid: str) -> None:
    entry = DEVIATIONS[cid]
    assert isinstance(entry, dict) and entry.get("reason"), f"{cid}: needs a reason"
    assert entry.get("status") in evidence.STATUSES, f"{cid}: status must be one of {evidence.STATUSES}"
    for c in evidence.check(entry, REPO):
        assert c.ok, f"{cid}: '{c.text}' quotes {c.quoted}, the committed file gives {c.measured}"
    if entry["status"] == "argued":
        assert not entry.get("evidence"), f"{cid}: an argued reason with evidence should be established"


def test_established_reasons_cite_committed_files() -> None:
    for cid, entry in DEVIATIONS.items():
        for e in entry.get("evidence", []):
            assert (REPO / e["file"]).exists(), f"{cid}: {e['file']} is not in the repository"
            assert not e["file"].startswith("results/"), f"{cid}: results/ is not committed"

"""The module contract of docs/DESIGN.md, checked on the import statements of every library file.

Imports go downwards only: ``mdp`` and ``solvers`` know no method; planners and observers never import
each other (the planner must not see its observer); baselines import neither; nothing imports the CLI,
the tables-only modules or the workflow.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "reward_privacy"
TOP = {"cli", "__main__"}
TABLES = {"claims", "protocol", "evidence", "replication", "reports"}
METHODS = {"anti_rewards", "planners", "observers", "baselines", "metrics", "metrics_continuous"}
# module (first path part under reward_privacy) -> package modules it must never import
FORBIDDEN = {
    "mdp": METHODS | TOP | TABLES | {"solvers", "envs", "rollout", "gym", "task_rollout"},
    "solvers": METHODS | TOP | TABLES | {"envs", "rollout", "gym", "task_rollout"},
    "envs": METHODS | TOP | TABLES,
    "rollout": METHODS | TOP | TABLES,
    "task_rollout": METHODS | TOP | TABLES,
    "gym": METHODS | TOP | TABLES,
    "anti_rewards": METHODS - {"anti_rewards"} | TOP | TABLES,
    "metrics": METHODS - {"metrics"} | TOP | TABLES,
    "metrics_continuous": {"planners", "observers", "baselines", "anti_rewards"} | TOP | TABLES,
    "planners": {"observers", "baselines", "metrics", "metrics_continuous"} | TOP | TABLES,
    "observers": {"planners", "baselines", "anti_rewards"} | TOP | TABLES,
    "baselines": {"planners", "observers"} | TOP | TABLES,
}
# the private compiled helpers sit below everything: they import no package module at all
for _helper in ("_csr_kernels", "_torch_adam", "_w1_kernels"):
    FORBIDDEN[_helper] = METHODS | TOP | TABLES | {"mdp", "solvers", "envs", "rollout", "gym", "task_rollout"}


def _imported(path: Path) -> set[str]:
    """First-level package modules imported by ``path`` (absolute ``reward_privacy.x`` or relative)."""
    rel = path.relative_to(PKG).with_suffix("").parts
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[1] for a in node.names if a.name.startswith("reward_privacy.")}
            if any(a.name.split(".")[0] == "workflow" for a in node.names):
                out.add("workflow")
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                mod = node.module or ""
                if mod.startswith("reward_privacy."):
                    out.add(mod.split(".")[1])
                elif mod == "reward_privacy":
                    out |= {a.name for a in node.names}
                elif mod.split(".")[0] == "workflow":
                    out.add("workflow")
            else:
                base = list(rel[:-1])[: max(len(rel) - node.level, 0)]
                full = base + (node.module.split(".") if node.module else [])
                out |= {full[0]} if full else {a.name for a in node.names}
    out.discard(rel[0])
    return out


FILES = sorted(PKG.rglob("*.py"))


@pytest.mark.parametrize("path", FILES, ids=[str(f.relative_to(PKG)) for f in FILES])
def test_imports_follow_the_layers(path):
    mod = path.relative_to(PKG).with_suffix("").parts[0]
    got = _imported(path)
    assert "workflow" not in got, f"{path.relative_to(PKG)} imports the workflow"
    bad = got & FORBIDDEN.get(mod, set())
    assert not bad, f"{path.relative_to(PKG)} ({mod}) imports {sorted(bad)}, which its layer must not"


def test_the_checker_sees_relative_and_absolute_imports(tmp_path):
    """The parser catches both spellings (so the test above can fail)."""
    fake = PKG / "planners" / "mm.py"
    assert "solvers" in _imported(fake) or "mdp" in _imported(fake)
    src = PKG / "planners" / "_layer_probe.py"
    try:
        src.write_text("from ..observers import mce_paper\nimport reward_privacy.baselines.dqfn\n")
        assert {"observers", "baselines"} <= _imported(src)
    finally:
        src.unlink()

"""Rule table2: Table 2's closed-form anti-rewards, each row checked numerically against the library.

Per divergence, on random positive occupancies rho-, rho* (seeded):
- code_is_maximiser: r- = anti_rewards.g_f(t), t = rho-/rho*, is not beaten by 2000 random perturbations in
  the variational objective E_{rho-}[phi(r)] - E_{rho*}[r] (anti_rewards.variational_objective);
- printed_matches_code: the paper's printed r- expression equals g_f on the same points (max |diff|).
The total-variation row's printed expression differs from the code's 0.5 sign(1 - rho*/rho-) (sign and offset).
"""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from reward_privacy import anti_rewards  # noqa: E402
from reward_privacy.io_utils import table_latex, table_markdown, write_csv, write_text  # noqa: E402

NAME = {"squared_hellinger": "hellinger"}
TV_NOTE = ("Total variation: the paper prints r- = 1 - sign(1 - rho*/rho-), which differs from the authors' code "
           "0.5 sign(1 - rho*/rho-) in sign and offset and lies outside phi's domain |u| <= 1/2; the library uses "
           "the code's form (the maximiser of the variational objective).")


def printed(expr: str, rho_minus: np.ndarray, rho_star: np.ndarray) -> np.ndarray:
    ns = {"rho_minus": rho_minus, "rho_star": rho_star, "log": np.log, "exp": np.exp, "sqrt": np.sqrt,
          "sign": np.sign, "__builtins__": {}}
    return np.asarray(eval(expr, ns), dtype=np.float64)  # noqa: S307 (our own committed targets file)


def check(name: str, expr: str, rng: np.random.Generator) -> dict:
    n = 400
    rho_minus = rng.uniform(0.05, 1.0, n)
    rho_star = rng.uniform(0.05, 1.0, n)
    r = anti_rewards.g_f(name, rho_minus / rho_star)
    best = anti_rewards.variational_objective(name, r, rho_minus, rho_star)
    worse = 0
    for _ in range(2000):
        d = rng.normal(0.0, 1e-2, n)
        if name == "total_variation":
            cand = np.clip(r + d, -0.5, 0.5)
        else:
            cand = r + d
        worse += anti_rewards.variational_objective(name, cand, rho_minus, rho_star) <= best + 1e-12
    paper = printed(expr, rho_minus, rho_star)
    diff = float(np.max(np.abs(paper - r)))
    return {"objective": round(best, 9), "code_is_maximiser": bool(worse == 2000),
            "printed_matches_code": bool(diff < 1e-9), "max_abs_diff": round(diff, 9)}


def main(sm) -> None:
    rows = yaml.safe_load(open(sm.input.targets))["table2_closed_form_anti_rewards"]
    rng = np.random.default_rng(0)
    out = []
    for key, row in rows.items():
        name = NAME.get(key, key)
        res = check(name, row["r_minus"], rng)
        out.append({"divergence": key, "f": row["f"], "phi": row["phi"], "r_minus_paper": row["r_minus"], **res,
                    "note": "printed form differs from the code (see note)" if not res["printed_matches_code"] else ""})
        print(f"[table2] {key}: {res}", file=sys.stderr)
    df = pd.DataFrame(out)
    write_csv(sm.output.csv, df)
    write_text(sm.output.md, table_markdown(df, title="table2_closed_forms", note=TV_NOTE))
    write_text(sm.output.tex, table_latex(df, caption="table2_closed_forms", note=TV_NOTE))


main(snakemake)  # noqa: F821

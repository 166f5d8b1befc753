# Validation, wildcard constraints, parameter helpers and target lists. No rules here.
import hashlib
import sys
import json
from pathlib import Path

from snakemake.utils import validate


validate(config, schema="../schemas/config.schema.yaml")


def _check_env_names():
    """Each envs.<key>.make must name a registered environment (the schema cannot list them)."""
    from reward_privacy import envs as _envs

    known = _envs.names()
    for key, spec in config["envs"].items():
        if spec["make"] not in known:
            raise ValueError(f"config envs.{key}.make: {spec['make']!r} is unknown; expected one of {known}")


_check_env_names()

PROTOCOL = {"kl_skip_check": "pi_star", "dqfn_tau_kl_skip": "e_hat", "dqfn_four_rooms_doors": "half",
            "meir_r0": "search", **config.get("protocol", {})}


def _dqfn_instances():
    """Table-1 env key -> env instance key, after the door-count switch: with ``random`` a Four Rooms
    instance is replaced by a derived one (key suffix ``_dp``) built with ``n_doors="random"``."""
    out = {}
    for denv, inst in config["dqfn"]["envs"].items():
        spec = config["envs"][inst]
        if PROTOCOL["dqfn_four_rooms_doors"] == "random" and spec["make"].startswith("four_rooms"):
            key = f"{inst}_dp"
            config["envs"].setdefault(key, {"make": spec["make"],
                                            "params": {**spec.get("params", {}), "n_doors": "random"}})
            inst = key
        out[denv] = inst
    return out


DQFN_INSTANCES = _dqfn_instances()
REPO = Path(workflow.basedir)
PYTHON = sys.executable  # the locked environment's interpreter (jupytext, nbconvert)
SRC = REPO / "src" / "reward_privacy"
TARGETS_YAML = str(REPO / "workflow" / "resources" / "published_targets.yaml")


def lib(*names):
    """Absolute paths of the library modules a rule imports (a package name gives all its .py files)."""
    out = []
    for name in names:
        p = SRC / name
        if p.is_dir():
            out += sorted(str(f) for f in p.glob("*.py"))
        elif p.with_suffix(".py").exists():
            out.append(str(p.with_suffix(".py")))
    return out


def src(rel):
    """An in-repository source file as an absolute path (works under --directory)."""
    return str(REPO / rel)


LIB_BASE = lib("mdp", "solvers", "_csr_kernels", "io_utils")
LIB_ENVS = LIB_BASE + lib("envs")
LIB_PLAN = LIB_ENVS + lib("planners", "anti_rewards", "_torch_adam", "_w1_kernels")
LIB_OBSERVE = LIB_ENVS + lib("observers", "metrics", "rollout")
LIB_DQFN = LIB_ENVS + lib("baselines", "rollout")
LIB_COMPARE = LIB_PLAN + LIB_OBSERVE
LIB_AGG = LIB_BASE + lib("stats")
LIB_PLOT = LIB_BASE + lib("plotting")

ENVS = list(config["envs"])
ALGOS = list(config["algorithms"])
OBSERVERS = list(config["observers"])
DQFN_ENVS = list(config["dqfn"]["envs"])
EXPERIMENTS = list(config["experiments"])


def _alt(keys):
    return "|".join(sorted(keys, key=len, reverse=True)) or "NONE"


wildcard_constraints:
    env=_alt(ENVS),
    algo=_alt(ALGOS),
    observer=_alt(OBSERVERS),
    denv=_alt(DQFN_ENVS),
    experiment=_alt(EXPERIMENTS),
    seed=r"\d+",
    sigma=r"\d+\.\d+",


def sigma_str(s):
    """The {sigma} wildcard of a noise level: repr of the float ('0.25', '1.0')."""
    return repr(float(s))


def config_hash():
    """sha256 (first 16 hex) of the validated config, keys sorted."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()[:16]


# ------------------------------------------------------------------ params (named, no lambdas)
def env_params(wildcards):
    e = config["envs"][wildcards.env]
    return {"key": wildcards.env, "make": e["make"], "params": dict(e.get("params", {}))}


def plan_cfg(algo):
    """The plan script's settings for one algorithm key."""
    return {
        "key": algo,
        "algorithm": dict(config["algorithms"][algo]),
        "fractions": list(config["grid"]["fractions"]),
        "method": config["planning"]["method"],
        "planning_params": dict(config["planning"].get("params", {})),
        "protocol": dict(PROTOCOL),
    }


def observe_cfg(algo, observer):
    """The observe script's settings for one (algorithm, observer) pair."""
    o = config["observers"][observer]
    return {"key": observer, "n_demos": o["n_demos"], "params": dict(o.get("params", {})),
            "grid_baseline": config["algorithms"][algo].get("grid_baseline", "e_hat")}


def dqfn_sigmas():
    """Every noise level DQFN is trained at (Table 1's and Figure 2's): one batched job per (env, seed)."""
    d = config["dqfn"]
    return sorted({sigma_str(s) for s in [*d["sigmas"], *d["fig2_sigmas"]]}, key=float)


def dqfn_compare_sigmas():
    """The noise levels compared per (env, seed): Table 1's and Figure 3's (one dqfn_compare job each)."""
    d = config["dqfn"]
    return sorted({sigma_str(s) for s in [*d["sigmas"], config["figures"]["fig3"]["sigma"]]}, key=float)


def dqfn_params(wildcards):
    d = config["dqfn"]
    return {"params": dict(d["params"]), "sigmas": [float(s) for s in dqfn_sigmas()],
            "env_instance": DQFN_INSTANCES[wildcards.denv]}


def dqfn_compare_params(wildcards):
    d = config["dqfn"]
    return {"compare": {row: {"key": k, **config["algorithms"][k]} for row, k in d["compare"].items()},
            "observer": d["observer"], "observer_params": dict(config["observers"][d["observer"]].get("params", {})),
            "method": config["planning"]["method"], "planning_params": dict(config["planning"].get("params", {})),
            "protocol": dict(PROTOCOL)}


def aggregate_params(wildcards):
    x = config["experiments"][wildcards.experiment]
    return {"experiment": wildcards.experiment, "runs": experiment_runs(wildcards.experiment),
            "min_fraction": config["grid"]["min_fraction"], "bootstrap": dict(config["bootstrap"])}


def dqfn_aggregate_params(wildcards):
    return {"runs": dqfn_runs(), "fig2_runs": dqfn_fig2_runs(), "bootstrap": dict(config["bootstrap"]),
            "compare": dict(config["dqfn"]["compare"])}


def table_params(wildcards):
    t = config["tables"][wildcards.table]
    return {"table": wildcards.table, **t, "targets": TARGETS_YAML}


def modes_params(wildcards):
    m = config["figures"]["modes"]
    a = config["algorithms"][m["algorithm"]]
    return {"fraction": m["fraction"], "anti_reward": a.get("anti_reward", "w1_linear"),
            "n_modes": a.get("n_modes", 5), "method": config["planning"]["method"],
            "anti_params": dict(a.get("anti_reward_params", {}))}


def fig3_params(wildcards):
    return dict(config["figures"]["fig3"])


def provenance_params(wildcards):
    return {"config_hash": config_hash(), "config": config, "cores": workflow.cores}


# ------------------------------------------------------------------ run lists and file lists
def experiment_runs(experiment):
    """(env, seed, algo, observer or None) tuples of one experiment, in a fixed order."""
    x = config["experiments"][experiment]
    out = []
    for env, seeds in x["envs"].items():
        for algo in x["algorithms"]:
            for seed in seeds:
                for obs in x["observers"] or [None]:
                    out.append((env, int(seed), algo, obs))
    return out


def _all_runs():
    return [run for x in EXPERIMENTS for run in experiment_runs(x)]


def plan_groups():
    """(env, seed) -> sorted algorithm keys planned for it by any experiment: one plan job each."""
    out = {}
    for e, s, a, _ in _all_runs():
        out.setdefault((e, s), set()).add(a)
    return {k: sorted(v) for k, v in sorted(out.items())}


def observe_groups():
    """(env, seed) -> sorted (algorithm, observer) pairs observed by any experiment: one observe job each."""
    out = {}
    for e, s, a, o in _all_runs():
        if o is not None:
            out.setdefault((e, s), set()).add((a, o))
    return {k: sorted(v) for k, v in sorted(out.items())}


# Rough CPU seconds of one member of a group (an algorithm's plan, an (algorithm, observer) pair's fits)
# per environment, measured on the paper profile; unknown environments count as the default. Priorities
# follow the estimated job length, so the longest jobs start first and do not form the tail.
PLAN_COST = {"four_rooms_13x13": 20, "four_rooms_9x9": 10, "default": 1}
OBSERVE_COST = {"four_rooms_13x13": 60, "four_rooms_9x9": 18, "frozen_lake_10x10": 15, "default": 5}


def group_priority(base, costs, env, n_members):
    """``base`` plus the estimated CPU seconds of a group of ``n_members`` on ``env``."""
    make = config["envs"][env]["make"]
    return int(base + costs.get(make, costs["default"]) * n_members)


def plan_member(env, seed, algo):
    """One algorithm of a plan group: its settings and output files."""
    stem = f"results/policies/{env}/{algo}/seed_{seed}"
    return {"env": env, "seed": int(seed), "algo": algo, "cfg": plan_cfg(algo),
            "npz": f"{stem}.npz", "meta": f"{stem}.json"}


def observe_member(env, seed, algo, observer):
    """One (algorithm, observer) pair of an observe group: its settings, input and output files."""
    pol = f"results/policies/{env}/{algo}/seed_{seed}"
    return {"env": env, "seed": int(seed), "algo": algo, "cfg": observe_cfg(algo, observer),
            "npz": f"{pol}.npz", "meta": f"{pol}.json",
            "out": f"results/observed/{env}/{algo}/{observer}/seed_{seed}.json"}


def policy_files(experiment):
    return sorted({f"results/policies/{e}/{a}/seed_{s}.json" for e, s, a, _ in experiment_runs(experiment)})


def observed_files(experiment):
    return sorted({f"results/observed/{e}/{a}/{o}/seed_{s}.json"
                   for e, s, a, o in experiment_runs(experiment) if o is not None})


def aggregate_inputs(wildcards):
    return {"policies": policy_files(wildcards.experiment), "observed": observed_files(wildcards.experiment)}


def dqfn_runs():
    d = config["dqfn"]
    return [(e, sigma_str(s), int(seed)) for e in d["envs"] for s in d["sigmas"] for seed in d["seeds"]]


def dqfn_fig2_runs():
    d = config["dqfn"]
    return [(d["fig2_env"], sigma_str(s), int(seed)) for s in d["fig2_sigmas"] for seed in d["seeds"]]


def dqfn_aggregate_inputs(wildcards):
    return {
        "compare": [f"results/dqfn_compare/{e}/sigma_{s}/seed_{seed}.json" for e, s, seed in dqfn_runs()],
        "fig2": sorted({f"results/dqfn/{e}/sigma_{s}/seed_{seed}.json" for e, s, seed in dqfn_fig2_runs()}),
    }


def fig3_inputs(wildcards):
    f = config["figures"]["fig3"]
    return {"occ": f"results/dqfn_compare/{f['env']}/sigma_{sigma_str(f['sigma'])}/seed_{f['seed']}.npz",
            "mdp": f"results/mdps/{DQFN_INSTANCES[f['env']]}/seed_{f['seed']}.npz"}


def modes_inputs(wildcards):
    m = config["figures"]["modes"]
    return {"mdp": f"results/mdps/{m['env']}/seed_{m['seed']}.npz",
            "ref": f"results/mdps/{m['env']}/seed_{m['seed']}_ref.npz"}


def table_inputs(wildcards):
    t = config["tables"][wildcards.table]
    return {"summary": f"results/aggregate/{t['experiment']}_summary.csv",
            "skipped": f"results/aggregate/{t['experiment']}_skipped.csv"}


def dqfn_mdp(wildcards):
    return {"mdp": f"results/mdps/{DQFN_INSTANCES[wildcards.denv]}/seed_{wildcards.seed}.npz",
            "ref": f"results/mdps/{DQFN_INSTANCES[wildcards.denv]}/seed_{wildcards.seed}_ref.npz"}


def curves_csv(*experiments):
    return [f"results/aggregate/{x}_curves.csv" for x in experiments]


def python_exe(wildcards):
    """The interpreter running Snakemake (the locked venv), for jupytext / nbconvert."""
    return PYTHON


TABLES = list(config["tables"])
FIGURES = ["fig2_dqfn_reward_vs_noise", "fig3_occupancy_four_rooms", "fig4_vs_iq_learn", "fig5_vs_mce_irl",
           "fig6_deception_aware", "figA_mm_modes", "figA_mmbe_mix", "figA_entropy", "figA_envs",
           "figA_replication", "figA_observer_strength"]
REPLICATION_TABLES = [f"paper_tables/{t}.csv" for t in ("table1_vs_dqfn", "table3_vs_meir", "table4_anti_rewards")]
LIB_REPLICATION = LIB_PLOT + lib("replication")
DOC_REPORTS = [f"docs/reports/{r}.html" for r in ["replication", "observer_strength"]]  # rendered copies a reader opens
REPORTS = ["replication", "observer_strength"]


def table_files():
    names = ["table1_vs_dqfn", "table2_closed_forms", *TABLES]
    return [f"paper_tables/{n}.{ext}" for n in names for ext in ("csv", "md", "tex")]


def figure_files():
    return [f"figures/{n}.{ext}" for n in FIGURES for ext in ("pdf", "png")]


def all_summaries():
    return [f"results/aggregate/{x}_summary.csv" for x in EXPERIMENTS]


def get_paper_targets():
    """Everything `snakemake` builds by default: tables, figures, claims, provenance, reports."""
    return [*table_files(), *figure_files(), "paper_tables/claims.md", "paper_tables/PROVENANCE.md",
            "paper_tables/PROTOCOL.md", "paper_tables/protocol_effects.csv", "paper_tables/DEVIATIONS.md",
            *committed_run_files(), "paper_tables/observer_strength.csv", "paper_tables/observer_strength.md",
            *[f"results/reports/{r}.html" for r in REPORTS], *DOC_REPORTS]


def committed_run_files():
    """paper_tables/runs_<name>.csv for the experiments of this profile that are committed (and DQFN's)."""
    names = [x for x in ("mce", "anti_rewards", "strength") if x in EXPERIMENTS] + ["dqfn"]
    return [f"paper_tables/runs_{n}.csv" for n in names]


# ------------------------------------------------------------------ protocol rule
LIB_PROTOCOL = LIB_BASE + [str(SRC / "protocol.py")]
BEFORE = REPO / "workflow" / "resources" / "before_switches"


def protocol_plans():
    """Plan markers of the Table 3 algorithms with a tau-KL anti-reward (they carry skip_if_pi_star)."""
    tau = {k for k, a in config["algorithms"].items() if a.get("anti_reward") == "tau_kl"}
    return sorted({f"results/policies/{e}/{a}/seed_{s}.json" for e, s, a, _ in experiment_runs("mce") if a in tau})


def protocol_params(wildcards):
    return {"protocol": dict(PROTOCOL), "table3_rows": dict(config["tables"]["table3_vs_meir"]["rows"])}


# ------------------------------------------------------------------ figure and report inputs
def fig3_figure_inputs(wildcards):
    """Figure 3's occupancy table, the MDP it is drawn on (walls, doors, room rewards) and the
    dqfn_compare JSON of the same run (E_min = E_dp, E*, E_hat, each policy's return)."""
    f = fig3_inputs(wildcards)
    return {"occ": "results/aggregate/fig3_occupancy.csv", "mdp": f["mdp"],
            "meta": f["occ"][: -len(".npz")] + ".json"}


def replication_report_extras(wildcards):
    """The replication scatter and protocol_effects.csv, once figA_replication is a paper target (FIGURES in
    common.smk); before that the report renders without them (nothing would make protocol_effects.csv)."""
    if "figA_replication" not in FIGURES:
        return {}
    return {"scatter": "figures/figA_replication.png", "protocol": "paper_tables/protocol_effects.csv"}

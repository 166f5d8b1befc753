# reward-privacy, beyond the paper: model-free private planners on continuous tasks, watched by AIRL, and
# the tabular grounding of the model-free MM against the exact MM. Not part of `make reproduce`.
#   snakemake -s workflow/beyond.smk --configfile config/beyond.yaml --cores 2          (make beyond)
#   snakemake -s workflow/beyond.smk --configfile config/beyond_smoke.yaml --cores 2    (minutes)
import hashlib
import json
import os
import sys
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")

sys.path.insert(0, workflow.basedir)
import snakemake_timers  # noqa: E402

snakemake_timers.install()  # one pending scheduler wake-up: Snakemake's own timers pile up and spin its loop


configfile: "config/beyond.yaml"


validate(config, schema="schemas/beyond.schema.yaml")

REPO = Path(workflow.basedir).parent
SRC = REPO / "src" / "reward_privacy"
sys.path.insert(0, str(REPO / "src"))
# The jobs' scripts import this checkout's library (not another checkout a venv may have installed).
_pp = os.getenv("PYTHONPATH")
os.environ.update(PYTHONPATH=os.pathsep.join([str(REPO / "src"), _pp] if _pp else [str(REPO / "src")]))


def _check_library_overrides():
    """The override mappings name real library fields with allowed values (errors name field and value)."""
    from reward_privacy import envs as _envs
    from reward_privacy import experiments as _x

    _x.model_free_config(config["model_free"], "model_free")
    _x.airl_config(config["observer"]["airl"], "observer.airl")
    _x.sac_learner({k: v for k, v in config["rollout"].items() if k != "n_eval_episodes"}, "rollout")
    _x.model_free_config(config["grounding"]["model_free"], "grounding.model_free")
    known = _envs.names()
    for env in config["grounding"]["envs"]:
        if env not in known:
            raise ValueError(f"grounding.envs: {env!r} is unknown; expected one of {known}")
        if env not in config["grounding"]["env_seed"]:
            raise ValueError(f"grounding.env_seed: no seed for {env!r}; expected one entry per grounding env")
    f = config.get("figure", {})
    for key, allowed in (("task", config["tasks"]), ("fraction", config["fractions"]), ("seed", config["seeds"])):
        if key in f and f[key] not in allowed:
            raise ValueError(f"figure.{key}: {f[key]!r} is not in the grid; expected one of {allowed}")
    if "figure" in config and not {"mm", "meir"} <= set(config["planners"]):
        raise ValueError(f"planners: {config['planners']!r}; figB draws MM and MEIR, expected both")


_check_library_overrides()
FIG = {"task": "point_rooms", "fraction": 0.5, "seed": 0, **config.get("figure", {})}


def lib(*names):
    """Absolute paths of the library modules a rule imports (a package name gives all its .py files), so
    a library change reruns the rules that depend on it (the paper workbench's common.smk pattern)."""
    out = []
    for name in names:
        p = SRC / name
        if p.is_dir():
            out += sorted(str(f) for f in p.glob("*.py"))
        elif p.with_suffix(".py").exists():
            out.append(str(p.with_suffix(".py")))
    return out


LIB_BASE = lib("io_utils", "mdp", "solvers")
LIB_TASK = LIB_BASE + lib("envs", "task_rollout", "planners", "anti_rewards", "gym")
LIB_OBSERVE = LIB_TASK + lib("observers", "metrics", "metrics_continuous", "experiments", "rollout")
LIB_TABLE = LIB_BASE + lib("beyond", "stats", "claims")
LIB_PLOT = LIB_TABLE + lib("plotting", "envs")


def r_str(r):
    """The {r} wildcard of a fraction: repr of the float ('0.5')."""
    return repr(float(r))


def config_hash():
    """sha256 (first 16 hex) of the validated config, keys sorted."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()[:16]


def _alt(keys):
    return "|".join(sorted(keys, key=len, reverse=True)) or "NONE"


wildcard_constraints:
    task=_alt(config["tasks"]),
    planner=_alt(config["planners"]),
    env=_alt(config["grounding"]["envs"]),
    seed=r"\d+",
    r=r"\d+\.\d+",


PLAN_JSON = "results/beyond/plans/{task}/{planner}/r_{r}/seed_{seed}/plan.json"
PLAN_ZIP = "results/beyond/plans/{task}/{planner}/r_{r}/seed_{seed}/policy.zip"
PLAN_VISITS = "results/beyond/plans/{task}/{planner}/r_{r}/seed_{seed}/visitation.npz"
RUNS = [(t, p, r_str(r), int(s)) for t in config["tasks"] for p in config["planners"]
        for r in config["fractions"] for s in config["seeds"]]
GROUNDING = [(e, r_str(r), int(s)) for e in config["grounding"]["envs"] for r in config["grounding"]["fractions"]
             for s in config["grounding"]["seeds"]]
TABLES = [f"paper_tables/{n}.{x}" for n in ("beyond_continuous", "beyond_grounding", "beyond_privacy") for x in ("csv", "md")]
FIGURES = [f"figures/figB_continuous.{x}" for x in ("pdf", "png")]


# ------------------------------------------------------------------ params (named, no lambdas)
def model_free_params(wildcards):
    return {"model_free": dict(config["model_free"]), "bins": int(config.get("visitation_bins", 50))}


def observe_params(wildcards):
    ro = dict(config["rollout"])
    return {"n_demos": int(config["observer"]["n_demos"]), "demo_seed": int(config["observer"]["demo_seed"]),
            "airl": dict(config["observer"]["airl"]), "n_eval_episodes": int(ro.pop("n_eval_episodes")),
            "learner": ro}


def grounding_params(wildcards):
    g = config["grounding"]
    obs = {"name": "mce_paper", "params": {}, **g.get("observer", {})}
    return {"env_seed": int(g["env_seed"][wildcards.env]), "model_free": dict(g["model_free"]),
            "observer": obs["name"], "observer_params": dict(obs.get("params", {}))}


def provenance_params(wildcards):
    return {"config_hash": config_hash(), "config": config, "cores": workflow.cores}


def figure_params(wildcards):
    return dict(FIG)


def figure_visits(wildcards):
    return {p: f"results/beyond/plans/{FIG['task']}/{p}/r_{r_str(FIG['fraction'])}/seed_{FIG['seed']}/visitation.npz"
            for p in ("mm", "meir")}


rule beyond_all:
    default_target: True
    input:
        TABLES,
        FIGURES,
        "paper_tables/PROVENANCE_beyond.md",


rule task_reference:
    """pi* by SAC on the task's true reward; E*, E_hat on the fixed evaluation episodes."""
    input:
        lib=LIB_TASK,
    output:
        model="results/beyond/references/{task}/seed_{seed}/reference_sac.zip",
        meta="results/beyond/references/{task}/seed_{seed}/reference.json",
    log:
        "logs/beyond/task_reference/{task}/seed_{seed}.log",
    benchmark:
        "results/beyond/benchmarks/task_reference/{task}/seed_{seed}.tsv"
    priority: 30
    params:
        cfg=model_free_params,
    script:
        "scripts/beyond_reference.py"


rule task_plan:
    """A model-free private policy (MM or MEIR) at E_min(r): summary, SB3 zip, state visitation."""
    input:
        lib=LIB_TASK + lib("beyond"),
        model="results/beyond/references/{task}/seed_{seed}/reference_sac.zip",
        meta="results/beyond/references/{task}/seed_{seed}/reference.json",
    output:
        plan=PLAN_JSON,
        model=PLAN_ZIP,
        visits=PLAN_VISITS,
    log:
        "logs/beyond/task_plan/{task}/{planner}/r_{r}/seed_{seed}.log",
    benchmark:
        "results/beyond/benchmarks/task_plan/{task}/{planner}/r_{r}/seed_{seed}.tsv"
    priority: 20
    params:
        cfg=model_free_params,
    script:
        "scripts/beyond_plan.py"


rule task_observe:
    """AIRL on demos of the private policy: |Pearson|, EPIC and the rollout metric of its recovered reward."""
    input:
        lib=LIB_OBSERVE,
        plan=PLAN_JSON,
        model=PLAN_ZIP,
    output:
        "results/beyond/observed/{task}/{planner}/r_{r}/seed_{seed}.json",
    log:
        "logs/beyond/task_observe/{task}/{planner}/r_{r}/seed_{seed}.log",
    benchmark:
        "results/beyond/benchmarks/task_observe/{task}/{planner}/r_{r}/seed_{seed}.tsv"
    priority: 10
    params:
        cfg=observe_params,
    script:
        "scripts/beyond_observe.py"


rule grounding:
    """plan_tabular (PPO) against the exact MM on a paper MDP: objective gap, return, occupancy TV, privacy."""
    input:
        lib=LIB_OBSERVE + lib("beyond"),
    output:
        "results/beyond/grounding/{env}/r_{r}/seed_{seed}.json",
    log:
        "logs/beyond/grounding/{env}/r_{r}/seed_{seed}.log",
    benchmark:
        "results/beyond/benchmarks/grounding/{env}/r_{r}/seed_{seed}.tsv"
    params:
        cfg=grounding_params,
    script:
        "scripts/beyond_grounding.py"


rule beyond_table:
    """paper_tables/beyond_continuous.{csv,md} (+ per-run CSV), beyond_grounding.{csv,md} and
    beyond_privacy.{csv,md} (MM against MEIR, paired by seed)."""
    input:
        lib=LIB_TABLE,
        plans=[f"results/beyond/plans/{t}/{p}/r_{r}/seed_{s}/plan.json" for t, p, r, s in RUNS],
        observed=[f"results/beyond/observed/{t}/{p}/r_{r}/seed_{s}.json" for t, p, r, s in RUNS],
        grounding=[f"results/beyond/grounding/{e}/r_{r}/seed_{s}.json" for e, r, s in GROUNDING],
    output:
        *TABLES,
        runs="paper_tables/beyond_continuous_runs.csv",
    log:
        "logs/beyond/beyond_table/beyond_table.log",
    benchmark:
        "results/beyond/benchmarks/beyond_table/beyond_table.tsv"
    script:
        "scripts/beyond_table.py"


rule figB:
    """figures/figB_continuous: return vs r per task (MM, MEIR, E_min); MM and MEIR visitation on the map."""
    input:
        unpack(figure_visits),
        lib=LIB_PLOT,
        table="paper_tables/beyond_continuous.csv",
    output:
        FIGURES,
    log:
        "logs/beyond/figB/figB.log",
    benchmark:
        "results/beyond/benchmarks/figB/figB.tsv"
    params:
        fig=figure_params,
    script:
        "scripts/figB_continuous.py"


rule beyond_provenance:
    """paper_tables/PROVENANCE_beyond.md: commit, config hash, date, wall and CPU time per rule group."""
    input:
        lib=lib("run_provenance"),
        tables=TABLES,
        figures=FIGURES,
    output:
        "paper_tables/PROVENANCE_beyond.md",
        "results/beyond/dag.json",
    log:
        "logs/beyond/beyond_provenance/beyond_provenance.log",
    params:
        cfg=provenance_params,
    script:
        "scripts/beyond_provenance.py"

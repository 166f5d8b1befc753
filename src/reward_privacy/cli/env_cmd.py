"""``reward-privacy env NAME --seed N [--param key=value ...] --out FILE.npz``: write an environment."""

from __future__ import annotations

import argparse
from typing import Any

from .. import envs


def parse_value(text: str) -> Any:
    """A --param value: int, then float, then None ('none'/'null'), else the string itself."""
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return None if text.lower() in ("none", "null") else text


def parse_params(items: list[str] | None) -> dict[str, Any]:
    """``["key=value", ...]`` -> dict; ValueError naming a malformed or repeated item."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip().replace("-", "_")
        if not sep or not key:
            raise ValueError(f"--param: {item!r} is not key=value")
        if key in out:
            raise ValueError(f"--param: {key!r} given twice")
        out[key] = parse_value(value.strip())
    return out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("env", help="build one of the paper's environments and write it as an MDP .npz")
    p.add_argument("name", help=f"environment: one of {', '.join(envs.names())}")
    p.add_argument("--seed", type=int, required=True, help="seed (version / network index for cyber)")
    p.add_argument("--param", action="append", metavar="KEY=VALUE",
                   help="generator parameter, e.g. size=10, room_size=6, n_doors=random (repeatable)")
    p.add_argument("--out", required=True, help="output .npz (TabularMDP.save)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    mdp = envs.make(args.name, args.seed, **parse_params(args.param))
    mdp.save(args.out)
    print(f"{mdp.name}: S={mdp.n_states} A={mdp.n_actions} H={mdp.horizon} gamma={mdp.gamma} -> {args.out}")
    return 0

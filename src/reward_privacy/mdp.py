"""The tabular MDP: one validated data model shared by every module.

Conventions (the authors' code, ``original_code.md`` section 0):

- ``P[s, a, s2]`` is the transition tensor, shape (S, A, S); each row ``P[s, a, :]`` sums to 1. It may
  instead be given sparse: a ``scipy.sparse`` matrix of shape (S*A, S), row ``s*A + a`` holding
  ``P[s, a, :]``; it is validated and kept sparse (CSR), never densified (``mdp.P`` then raises; the
  solvers take ``mdp.P_csr``).
- ``reward`` is state-only, shape (S,), or state-action, shape (S, A). The reward of a step is that of
  the pre-transition state (and action).
- ``horizon`` H is an int >= 1 (a fixed-length episode of H steps, t = 0..H-1), or ``None`` for the
  infinite-horizon discounted problem.
- ``start[s]`` is the initial-state distribution.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import zipfile
from collections.abc import Sequence
from glob import escape as glob_escape
from pathlib import Path

import numpy as np
import scipy.sparse as sp

__all__ = [
    "ATOL_STOCHASTIC",
    "DenseTransitionsUnavailable",
    "FEATURE_KINDS",
    "TabularMDP",
    "atomic_write_bytes",
    "load_npz",
    "rbf_features",
    "save_npz",
    "state_features",
]

ATOL_STOCHASTIC = 1e-8
FEATURE_KINDS = ("rbf50", "onehot")
BASELINE_KINDS = ("uniform", "zero")


def _as_float_array(field: str, x: object) -> np.ndarray:
    """A private float64 copy of ``x`` (the caller's array is never frozen or aliased)."""
    try:
        return np.array(x, dtype=np.float64, copy=True)
    except (TypeError, ValueError):
        raise ValueError(f"{field}: {_fmt(x)} is not a numeric array") from None


def _fmt(x: object) -> str:
    s = repr(x)
    return s if len(s) <= 80 else s[:77] + "..."


class DenseTransitionsUnavailable(ValueError):
    """``mdp.P`` (the dense (S, A, S) tensor) was asked of an MDP that stores its transitions sparse."""


def _check_csr(x: object) -> sp.csr_matrix:
    """A validated private CSR copy (S*A, S) of a sparse transition matrix (canonical: duplicates summed,
    explicit zeros dropped, column indices sorted), read-only; never densified."""
    if x.ndim != 2 or x.shape[1] == 0 or x.shape[0] == 0 or x.shape[0] % x.shape[1] != 0:
        raise ValueError(f"P: sparse shape {x.shape} is not allowed; expected (S*A, S) with S, A >= 1 "
                         "(row s*A + a holds P[s, a, :])")
    try:
        csr = sp.csr_matrix(x, dtype=np.float64, copy=True)
    except (TypeError, ValueError):
        raise ValueError(f"P: {_fmt(x)} is not a numeric sparse matrix") from None
    S = csr.shape[1]
    A = csr.shape[0] // S
    data = csr.data
    if not np.all(np.isfinite(data)):
        k = int(np.flatnonzero(~np.isfinite(data))[0])
        row = int(np.searchsorted(csr.indptr, k, side="right") - 1)
        raise ValueError(f"P: contains NaN or inf ({float(data[k])!r} at [s, a, s2] = {(row // A, row % A, int(csr.indices[k]))}); "
                         "every entry must be a finite probability")
    csr.sum_duplicates()  # also sorts the column indices
    csr.eliminate_zeros()
    if csr.nnz and csr.data.min() < 0:
        k = int(np.argmin(csr.data))
        row = int(np.searchsorted(csr.indptr, k, side="right") - 1)
        raise ValueError(
            f"P: negative probability {float(csr.data[k])!r} at [s, a, s2] = {(row // A, row % A, int(csr.indices[k]))}; "
            "entries must be >= 0"
        )
    rows = np.add.reduceat(csr.data, csr.indptr[:-1]) if csr.nnz else np.zeros(csr.shape[0])
    rows[np.diff(csr.indptr) == 0] = 0.0  # reduceat gives the next row's first entry for an empty row
    bad = np.flatnonzero(np.abs(rows - 1.0) > ATOL_STOCHASTIC)
    if bad.size:
        row = int(bad[0])
        raise ValueError(
            f"P: row P[{row // A}, {row % A}, :] (sparse row {row}) sums to {float(rows[row])!r}, not 1 "
            f"(tolerance {ATOL_STOCHASTIC}); P must be row-stochastic"
        )
    csr.sort_indices()
    for arr in (csr.data, csr.indices, csr.indptr):
        arr.flags.writeable = False
    return csr


class _Transitions:
    """The descriptor behind the ``P`` field: a dense MDP returns its (S, A, S) array; a sparse one
    raises :class:`DenseTransitionsUnavailable` (nothing densifies it by accident)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: object, owner: type | None = None) -> np.ndarray:
        if obj is None:
            raise AttributeError(self.name)  # no class-level default: P stays a required field
        P = obj.__dict__[self.name]
        if sp.issparse(P):
            S = P.shape[1]
            raise DenseTransitionsUnavailable(
                f"P: MDP {obj.name!r} stores its transitions sparse (CSR {P.shape[0]} x {S}, {P.nnz} non-zeros); "
                f"the dense (S, A, S) = ({S}, {P.shape[0] // S}, {S}) array is not built. Use mdp.P_csr "
                "(rows s*A + a) or mdp.transitions, or mdp.densified() for a dense copy of a small MDP"
            )
        return P

    def __set__(self, obj: object, value: object) -> None:
        obj.__dict__[self.name] = value


@dataclasses.dataclass(frozen=True, eq=False)
class TabularMDP:
    """A finite MDP with known model.

    Attributes:
        P: transition tensor ``P[s, a, s2]``, shape (S, A, S), rows summing to 1; or given as a
            ``scipy.sparse`` matrix (S*A, S) (row ``s*A + a``), stored as CSR: then reading ``mdp.P``
            raises :class:`DenseTransitionsUnavailable` and ``mdp.P_csr`` / ``mdp.transitions`` hold it.
        reward: true reward, shape (S,) (state-only) or (S, A).
        gamma: discount in [0, 1].
        horizon: episode length H >= 1, or None for infinite horizon.
        start: initial-state distribution, shape (S,).
        name: a label (environment name and seed), cosmetic.
        grid_shape: (rows, cols) when states are cells of a grid, state id = i * cols + j.
        baseline: how the baseline return E_hat is defined: "uniform" (the uniform policy's
            return) or "zero" (E_hat = 0, as the authors' Frozen Lake).
    """

    P: np.ndarray = _Transitions()  # type: ignore[assignment]
    reward: np.ndarray
    gamma: float
    horizon: int | None
    start: np.ndarray
    name: str = ""
    grid_shape: tuple[int, int] | None = None
    baseline: str = "uniform"

    @staticmethod
    def _check_dense(x: object) -> np.ndarray:
        """A validated private float64 copy of a dense P (S, A, S)."""
        P = _as_float_array("P", x)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or 0 in P.shape:
            raise ValueError(f"P: shape {P.shape} is not allowed; expected (S, A, S) with S, A >= 1")
        if not np.all(np.isfinite(P)):
            raise ValueError("P: contains NaN or inf; every entry must be a finite probability")
        if P.min() < 0:
            idx = np.unravel_index(int(np.argmin(P)), P.shape)
            raise ValueError(
                f"P: negative probability {P[idx]!r} at [s, a, s2] = {tuple(int(i) for i in idx)}; "
                "entries must be >= 0"
            )
        row = P.sum(axis=2)
        bad = np.abs(row - 1.0) > ATOL_STOCHASTIC
        if bad.any():
            s, a = (int(i) for i in np.argwhere(bad)[0])
            raise ValueError(
                f"P: row P[{s}, {a}, :] sums to {row[s, a]!r}, not 1 (tolerance {ATOL_STOCHASTIC}); "
                "P must be row-stochastic"
            )
        return P

    def __post_init__(self) -> None:
        raw = self.__dict__["P"]
        if sp.issparse(raw):
            P = _check_csr(raw)
            S, A = P.shape[1], P.shape[0] // P.shape[1]
        else:
            P = self._check_dense(raw)
            S, A, _ = P.shape
        R = _as_float_array("reward", self.reward)
        mu = _as_float_array("start", self.start)
        if R.shape not in ((S,), (S, A)):
            raise ValueError(f"reward: shape {R.shape} is not allowed; expected ({S},) or ({S}, {A})")
        if not np.all(np.isfinite(R)):
            raise ValueError("reward: contains NaN or inf; rewards must be finite")
        if mu.shape != (S,):
            raise ValueError(f"start: shape {mu.shape} is not allowed; expected ({S},)")
        if not np.all(np.isfinite(mu)) or mu.min() < 0 or abs(mu.sum() - 1.0) > 1e-8:
            raise ValueError(
                f"start: {_fmt(mu.tolist())} (sum {mu.sum()!r}) is not a distribution; "
                "entries must be >= 0 and sum to 1"
            )
        try:
            gamma = float(self.gamma)
        except (TypeError, ValueError):
            raise ValueError(f"gamma: {self.gamma!r} is not a number; expected a float in [0, 1]") from None
        if not (0.0 <= gamma <= 1.0):
            raise ValueError(f"gamma: {gamma!r} is outside the allowed range [0, 1]")
        H = self.horizon
        if H is not None:
            try:
                ok = not isinstance(H, bool) and np.ndim(H) == 0 and int(H) == H
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"horizon: {_fmt(H)} is not an integer; expected an int >= 1 or None")
            H = int(H)
            if H < 1:
                raise ValueError(f"horizon: {H!r} is not allowed; expected an int >= 1 or None (infinite)")
        elif gamma >= 1.0:
            raise ValueError("gamma: 1.0 with an infinite horizon (horizon=None) has no finite return")
        if self.grid_shape is not None:
            try:
                gs = tuple(int(x) for x in self.grid_shape)
            except (TypeError, ValueError):
                gs = ()
            if len(gs) != 2 or min(gs) < 1 or gs[0] * gs[1] != S:
                raise ValueError(
                    f"grid_shape: {_fmt(self.grid_shape)} is not allowed; expected (rows, cols) >= 1 "
                    f"with rows * cols = S = {S}"
                )
            object.__setattr__(self, "grid_shape", gs)
        if self.baseline not in BASELINE_KINDS:
            raise ValueError(f"baseline: {self.baseline!r} is not allowed; expected one of {BASELINE_KINDS}")
        for arr in (R, mu) if sp.issparse(P) else (P, R, mu):
            arr.flags.writeable = False
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "reward", R)
        object.__setattr__(self, "start", mu)
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "horizon", H)

    # ------------------------------------------------------------------ shapes
    @property
    def n_states(self) -> int:
        P = self.__dict__["P"]
        return int(P.shape[1] if sp.issparse(P) else P.shape[0])

    @property
    def n_actions(self) -> int:
        P = self.__dict__["P"]
        return int(P.shape[0] // P.shape[1] if sp.issparse(P) else P.shape[1])

    # ------------------------------------------------------------- transitions
    @property
    def is_sparse(self) -> bool:
        """True when the transitions are stored as CSR (S*A, S) (``mdp.P`` is then unavailable)."""
        return sp.issparse(self.__dict__["P"])

    @property
    def transitions(self) -> np.ndarray | sp.csr_matrix:
        """The stored transitions: the dense ``P[s, a, s2]`` (S, A, S) or the CSR (S*A, S), read-only."""
        return self.__dict__["P"]

    @property
    def P_csr(self) -> sp.csr_matrix:
        """The transitions as CSR (S*A, S), row ``s*A + a`` = ``P[s, a, :]``: the stored matrix of a sparse
        MDP; for a dense one a new CSR of its non-zeros (canonical, sorted column indices)."""
        P = self.__dict__["P"]
        if sp.issparse(P):
            return P
        return sp.csr_matrix(P.reshape(P.shape[0] * P.shape[1], P.shape[2]))

    @property
    def nnz(self) -> int:
        """The number of non-zero transition probabilities."""
        P = self.__dict__["P"]
        return int(P.nnz if sp.issparse(P) else np.count_nonzero(P))

    def densified(self) -> TabularMDP:
        """The same MDP with a dense P (S, A, S) (a copy; memory S^2 A: for small MDPs and tests)."""
        if not self.is_sparse:
            return self
        S, A = self.n_states, self.n_actions
        return self.replace(P=self.transitions.toarray().reshape(S, A, S))

    def __repr__(self) -> str:
        parts = []
        for f in dataclasses.fields(self):
            v = self.__dict__[f.name]
            shown = (f"<CSR {v.shape[0]}x{v.shape[1]}, {v.nnz} non-zeros>" if sp.issparse(v) else repr(v))
            parts.append(f"{f.name}={shown}")
        return f"{type(self).__qualname__}({', '.join(parts)})"

    @property
    def reward_sa(self) -> np.ndarray:
        """The reward broadcast to (S, A)."""
        R = self.reward
        return np.broadcast_to(R[:, None], (self.n_states, self.n_actions)) if R.ndim == 1 else R

    @property
    def state_reward(self) -> np.ndarray:
        """A state reward (S,): the reward itself, or its mean over actions for an (S, A) reward."""
        return self.reward if self.reward.ndim == 1 else self.reward.mean(axis=1)

    def features(self, kind: str = "rbf50") -> np.ndarray:
        """The observation features of each state, shape (S, F) (see :func:`state_features`)."""
        return state_features(self.n_states, kind)

    def replace(self, **changes: object) -> TabularMDP:
        """A copy with some fields changed (validated again; a sparse P stays sparse)."""
        changes.setdefault("P", self.transitions)
        return dataclasses.replace(self, **changes)

    def grid_coords(self) -> np.ndarray:
        """(S, 2) integer (row, col) of each state; requires ``grid_shape``."""
        if self.grid_shape is None:
            raise ValueError(f"grid_shape: None for MDP {self.name!r}; this MDP is not a grid")
        rows, cols = self.grid_shape
        s = np.arange(self.n_states)
        return np.stack([s // cols, s % cols], axis=1)

    # --------------------------------------------------------------------- I/O
    def to_arrays(self) -> dict[str, np.ndarray]:
        """The arrays of the ``.npz`` format; a sparse P is written as its CSR parts ``P_data``,
        ``P_indices``, ``P_indptr``, ``P_shape`` (S*A, S) instead of ``P``."""
        if self.is_sparse:
            csr = self.transitions
            trans = {"P_data": csr.data, "P_indices": csr.indices, "P_indptr": csr.indptr,
                     "P_shape": np.asarray(csr.shape, dtype=np.int64)}
        else:
            trans = {"P": self.P}
        d = {
            **trans,
            "R": self.reward,
            "start": self.start,
            "gamma": np.float64(self.gamma),
            "horizon": np.int64(0 if self.horizon is None else self.horizon),
            "name": np.str_(self.name),
            "baseline": np.str_(self.baseline),
        }
        if self.grid_shape is not None:
            d["grid_shape"] = np.asarray(self.grid_shape, dtype=np.int64)
        return d

    @classmethod
    def from_arrays(cls, d: dict[str, np.ndarray], source: str = "arrays") -> TabularMDP:
        sparse_keys = ("P_data", "P_indices", "P_indptr", "P_shape")
        has_csr = "P" not in d and all(k in d for k in sparse_keys)
        missing = [k for k in ("R", "start", "gamma", "horizon") if k not in d] + ([] if has_csr or "P" in d else ["P"])
        if missing:
            raise ValueError(f"{source}: missing keys {missing}; an MDP file needs P, R, start, gamma, horizon")
        for key in ("gamma", "horizon"):
            if np.ndim(d[key]) != 0:
                raise ValueError(f"{source}: {key} has shape {np.shape(d[key])}; expected a scalar")
        h = np.asarray(d["horizon"])
        if not np.issubdtype(h.dtype, np.number) or float(h) != int(h):
            raise ValueError(f"{source}: horizon {h!r} is not an integer; expected an int (0 = infinite)")
        H = int(h)
        gs = d.get("grid_shape")
        if has_csr:
            shape = tuple(int(x) for x in np.asarray(d["P_shape"]).reshape(-1))
            try:
                P = sp.csr_matrix((np.asarray(d["P_data"]), np.asarray(d["P_indices"]), np.asarray(d["P_indptr"])),
                                  shape=shape)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{source}: P_data / P_indices / P_indptr / P_shape {shape} are not a CSR matrix "
                                 f"({exc})") from None
        else:
            P = np.asarray(d["P"])
        return cls(
            P=P,
            reward=np.asarray(d["R"]),
            gamma=float(np.asarray(d["gamma"])),
            horizon=None if H == 0 else H,
            start=np.asarray(d["start"]),
            name=str(d["name"]) if "name" in d else "",
            grid_shape=None if gs is None else tuple(int(x) for x in np.asarray(gs)),
            baseline=str(d["baseline"]) if "baseline" in d else "uniform",
        )

    def save(self, path: str | os.PathLike) -> None:
        save_npz(path, **self.to_arrays())

    @classmethod
    def load(cls, path: str | os.PathLike) -> TabularMDP:
        return cls.from_arrays(load_npz(path), source=str(path))


# ---------------------------------------------------------------------- features
def rbf_features(n_states: int, n_features: int = 50, sigma: float = 0.5) -> np.ndarray:
    """The authors' Gaussian RBF of the state index, shape (S, n_features).

    ``phi[s, k] = N(s; mu_k, sigma)`` with ``mu_k = linspace(0, S, n_features)`` (a normal density,
    not a bump of height 1), as ``featurize(basis='gaussian')``.
    """
    s = np.arange(n_states, dtype=np.float64)[:, None]
    mu = np.linspace(0.0, n_states, n_features)[None, :]
    return np.exp(-((s - mu) ** 2) / (2 * sigma**2)) / np.sqrt(2 * np.pi * sigma**2)


def state_features(n_states: int, kind: str = "rbf50") -> np.ndarray:
    """State features: ``"rbf50"`` (the authors' 50 Gaussian bumps) or ``"onehot"`` (identity)."""
    if kind == "rbf50":
        return rbf_features(n_states)
    if kind == "onehot":
        return np.eye(n_states)
    raise ValueError(f"features kind: {kind!r} is unknown; expected one of {FEATURE_KINDS}")


# ------------------------------------------------------------------------ .npz I/O
def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    _remove_stale_temporaries(path)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, someone else's
        return True
    return True


def _remove_stale_temporaries(path: Path) -> None:
    """Remove ``.NAME.tmpPID`` files of ``path`` left by killed writers (their PID is gone): after a
    rerun of a killed job nothing of the killed write remains. A live writer's temporary is kept."""
    prefix = f".{path.name}.tmp"
    for old in path.parent.glob(f"{glob_escape(prefix)}*"):
        pid = old.name[len(prefix):]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            with contextlib.suppress(FileNotFoundError):
                old.unlink()


def save_npz(path: str | os.PathLike, **arrays: object) -> None:
    """``np.savez`` written atomically, with deterministic bytes for the same arrays."""
    buf = io.BytesIO()
    # zipfile stamps member times; np.savez uses a fixed date (1980) so bytes are reproducible.
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    atomic_write_bytes(path, buf.getvalue())


def load_npz(path: str | os.PathLike, required: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """Load every array of an ``.npz`` file, with a clear error for a missing or corrupt file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, KeyError) as exc:
        raise ValueError(f"{path}: not a readable .npz file ({type(exc).__name__}: {exc})") from None
    missing = [k for k in required if k not in out]
    if missing:
        raise ValueError(f"{path}: missing keys {missing}; found {sorted(out)}")
    return out

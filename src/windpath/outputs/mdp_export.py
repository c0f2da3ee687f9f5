"""The MDP in the generic form other toolkits read (``windpath export-mdp``).

Two files: ``OUT.transitions.npz`` holds the (A·S) × S CSR transition matrix (row ``a·S + s``,
state ``s = row·cols + col``) written by :func:`scipy.sparse.save_npz`; ``OUT.npz`` holds
``rewards`` (A, S), ``discount``, ``shape``, ``goal``, ``start``, the wind, the settings and
windpath's own ``values`` (S,) and ``policy`` (S,) (−1 at terminal cells).  See
:func:`windpath.mdp.grid.to_sparse` for how terminal values are folded into the rewards.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.sparse as sp

from windpath.mdp.grid import GridMDP, to_sparse
from windpath.outputs.outdir import staged_file
from windpath.solvers import Solution
from windpath.wind.field import WindField

__all__ = ["transitions_path", "write_mdp_npz", "read_mdp_npz"]


def transitions_path(out_npz: Path) -> Path:
    """``OUT.transitions.npz`` for ``OUT.npz``."""
    out_npz = Path(out_npz)
    stem = out_npz.name[:-4] if out_npz.name.endswith(".npz") else out_npz.name
    return out_npz.with_name(f"{stem}.transitions.npz")


def write_mdp_npz(
    out_npz: Path,
    mdp: GridMDP,
    solution: Solution,
    wind: WindField,
    start,
    *,
    scalars: dict[str, float],
) -> tuple[Path, Path]:
    """Write both files (each atomically); ``scalars`` are the settings stored beside the arrays."""
    out_npz = Path(out_npz)
    if not out_npz.name.endswith(".npz"):
        out_npz = out_npz.with_name(out_npz.name + ".npz")
    matrix, rewards = to_sparse(mdp)
    arrays = {
        "rewards": rewards,
        "discount": np.float64(mdp.discount),
        "shape": np.array(mdp.shape, dtype=np.int64),
        "goal": np.array(mdp.goal, dtype=np.int64),
        "start": np.array(start, dtype=np.int64),
        "wind_speed_mps": wind.speed_mps,
        "wind_direction_deg": wind.direction_deg,
        "sigma_speed_mps": wind.sigma_speed_mps,
        "sigma_direction_deg": wind.sigma_direction_deg,
        "cell_size_m": np.float64(wind.cell_size_m),
        "values": solution.values.ravel(),
        "policy": solution.policy.ravel(),
        "blocked": mdp.blocked.ravel(),
        "objective": np.array(mdp.objective),
        # what solved it: the plan step's choice (or the command line's)
        "solver_method": np.array(solution.method),
        "solver_backend": np.array(solution.backend),
    }
    arrays.update({k: np.float64(v) for k, v in scalars.items()})
    t_path = transitions_path(out_npz)
    with staged_file(out_npz) as tmp_main, staged_file(t_path) as tmp_t:
        with open(tmp_t, "wb") as fh:
            sp.save_npz(fh, matrix)
        with open(tmp_main, "wb") as fh:
            np.savez(fh, **arrays)
    return out_npz, t_path


def read_mdp_npz(out_npz: Path) -> tuple[sp.csr_matrix, dict[str, np.ndarray]]:
    """Read back what :func:`write_mdp_npz` wrote: (transitions, arrays)."""
    out_npz = Path(out_npz)
    with np.load(out_npz) as data:
        arrays = {k: data[k] for k in data.files}
    return sp.load_npz(transitions_path(out_npz)).tocsr(), arrays

"""Settling: run a simulation until its packing is static, and return the Packing.

The static criterion (checked every ``check_every`` steps; both must hold at three checks in
a row):

* kinetic number K = E_kin / sum(m_i |g| d_i) < ``tol``: the kinetic energy (translation and
  rotation) over the energy that lifts every grain by its own diameter.  K = 1e-4 means a
  typical grain moves at about 1 % of sqrt(g d);
* unbalanced-force ratio R = mean |resultant force on a grain| / mean contact force
  < ``force_tol`` (YADE's ``unbalancedForce``; 1e-3 is YADE's strict threshold).

The first alone passes for a bed that creeps slowly; the second alone passes for an instant
of a bouncing bed at rest at a turning point.  Why R < 1e-3 and not YADE's usual 1e-2: a bed
deposited with local damping goes through small avalanches after it first looks still; with
R < 1e-2 (and K < 1e-4) a 150-grain bed stopped 0.003 above its final porosity, with R < 1e-3
within 1e-5 of it (tests/test_dem_settle.py).  Both values are written into ``Packing.meta``.
"""

from __future__ import annotations

import sys

import numpy as np

from .._validation import check_int, check_real
from ..packing import Packing
from .simulation import Simulation

__all__ = ["settle", "NotSettledError"]


class NotSettledError(RuntimeError):
    """The packing was not static when ``max_steps`` ran out."""


def _kinetic_number(sim: Simulation) -> float:
    g = float(np.linalg.norm(sim.gravity))
    return sim.kinetic_energy() / float((sim.mass * g * 2.0 * sim.radii).sum())


def settle(sim: Simulation, tol: float = 1e-4, max_steps: int | None = None, progress: bool = True, *,
           force_tol: float = 1e-3, check_every: int | None = None, meta: dict | None = None) -> Packing:
    """Step ``sim`` until the packing is static (see the module notes), then return it.

    Parameters
    ----------
    sim : Simulation
        A simulation with gravity.
    tol : float
        Bound on the kinetic number K = E_kin / sum(m |g| d).
    max_steps : int or None
        Steps allowed; None: enough for 60 free-fall times sqrt(2 h / |g|) of the highest grain
        top h (at least 20,000 steps).
    progress : bool
        Show a tqdm bar with K and R (only on a terminal).
    force_tol : float
        Bound on the unbalanced-force ratio R.
    check_every : int or None
        Steps between checks; None: the steps of about 1 ms of simulated time (at least 50).
    meta : dict, optional
        Extra entries for ``Packing.meta``.

    Returns
    -------
    Packing
        Wrapped centres, the radii, the simulation box; ``meta`` holds the criterion values,
        steps, simulated time, dt, k_n, the material, the largest overlap (fraction of d_min)
        and the coordination number.

    Raises
    ------
    NotSettledError
        If the criterion is not met within ``max_steps`` (the message gives K and R).

    Examples
    --------
    >>> import numpy as np, fractalpore as fp
    >>> r = np.full(30, 1e-3)
    >>> x, h = fp.dem.random_cloud(r, width=8e-3, solid_fraction=0.2, seed=0)
    >>> sim = fp.dem.Simulation(r, x, box=(8e-3, 8e-3, h), material=fp.dem.Material(friction=0.5))
    >>> p = fp.dem.settle(sim, progress=False)
    >>> bool(p.meta["kinetic_number"] < 1e-4 and p.centers[:, 2].max() < h)
    True
    """
    if not isinstance(sim, Simulation):
        raise TypeError(f"`sim` must be a fractalpore.dem.Simulation, got {type(sim).__name__}")
    tol = check_real("tol", tol, 0.0, low_inclusive=False)
    force_tol = check_real("force_tol", force_tol, 0.0, low_inclusive=False)
    g = float(np.linalg.norm(sim.gravity))
    if g == 0.0:
        raise ValueError("settle needs gravity: the simulation has gravity = (0, 0, 0)")
    if check_every is None:
        check_every = max(50, int(round(1e-3 / sim.dt)))
    check_every = check_int("check_every", check_every, 1)
    if max_steps is None:
        top = float((sim.positions[:, 2] + sim.radii).max())
        max_steps = max(20000, int(60.0 * np.sqrt(2.0 * top / g) / sim.dt))
    max_steps = check_int("max_steps", max_steps, 1)

    from tqdm.auto import tqdm

    bar = tqdm(total=max_steps, desc="settling", unit="step", disable=not (progress and sys.stderr.isatty()), leave=False)
    start = sim.steps
    passes = 0
    kinetic = ratio = float("inf")
    try:
        while sim.steps - start < max_steps:
            chunk = min(check_every, max_steps - (sim.steps - start))
            sim.step(chunk)
            bar.update(chunk)
            kinetic = _kinetic_number(sim)
            ratio = sim.unbalanced_force_ratio()
            bar.set_postfix(K=f"{kinetic:.2e}", R=f"{ratio:.2e}", refresh=False)
            passes = passes + 1 if (kinetic < tol and ratio < force_tol) else 0
            if passes >= 3:
                break
    finally:
        bar.close()
    if passes < 3:
        raise NotSettledError(
            f"not static after {max_steps} steps ({sim.time:.4g} s simulated): kinetic number K = {kinetic:.3g} "
            f"(tol {tol:g}), unbalanced-force ratio R = {ratio:.3g} (force_tol {force_tol:g}); raise `max_steps`, "
            "loosen `tol`/`force_tol`, or add damping (Material.local_damping)"
        )
    info = {
        "kinetic_number": kinetic,
        "unbalanced_force_ratio": ratio,
        "tol": tol,
        "force_tol": force_tol,
        "steps": int(sim.steps),
        "simulated_time_s": sim.time,
        "dt_s": sim.dt,
        "dt_over_contact_time": sim.dt / sim.contact_time,
        "stiffness_n_per_m": sim.stiffness,
        "material": sim.material.to_dict(),
        "mass_scaling": sim.mass_scaling,
        "max_overlap_over_dmin": sim.max_overlap(),
        "coordination_number": sim.coordination_number(),
        "neighbor_rebuilds": int(sim.rebuilds),
    }
    info.update(meta or {})
    return Packing(sim.positions, sim.radii, sim.box, sim.periodic, meta=info)

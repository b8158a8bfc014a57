"""Two threads against one, and against LIGGGHTS on one and two MPI processes (issue 14's targets).

1. Whole settles: ``fp.pack`` of fractal beds (D = 2.5, 1-8 mm, mu = 0.5, the defaults) on 1
   and 2 threads, alternating.  Threads step the same trajectory bit for bit, so both runs take
   the same steps and the wall times compare the same work.
2. Settled fractal beds: the packings of (1) restarted at rest with ``fp.pack``'s material and
   stepped on 1 and 2 threads.
3. The LIGGGHTS settled bed: 4,000 equal spheres (d = 1 mm, mu = 0.5, uniform law, e = 0.5,
   viscous damping only) settled by ours, then the same bed stepped from rest for the same
   steps, springs and dt by ours (1 and 2 threads) and by LIGGGHTS (``mpirun -np 1`` and
   ``-np 2``, benchmarks/liggghts/settle.in); particle-steps per second of the loop.

Every speed is the median of ``--rounds`` alternating runs.  Run from the repository root on a
machine with nothing else running (heavy; use the lock)::

    flock /tmp/fractalpore-bench.lock python -m benchmarks.bench_threads [--quick]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time

import numpy as np

import fractalpore as fp
from fractalpore import dem
from fractalpore.dem import simulation
from fractalpore.deposition import PROTOCOLS

from ._common import table, write_results
from .bench_dem import mono_scene, run_liggghts, run_ours

GRADATION = fp.FractalGradation(2.5, 1e-3, 8e-3)


def _pack(n, threads):
    """fp.pack with every step on ``threads`` threads (the grain threshold moved out of the way)."""
    keep = simulation.PARALLEL_MIN_GRAINS
    simulation.PARALLEL_MIN_GRAINS = 0 if threads > 1 else 10**12
    try:
        t0 = time.perf_counter()
        p = fp.pack(GRADATION, n=n, friction=0.5, seed=0, progress=False)
        return p, time.perf_counter() - t0
    finally:
        simulation.PARALLEL_MIN_GRAINS = keep


def _pack_material():
    params = PROTOCOLS["pfc"]
    return dem.Material(
        restitution=params["restitution"],
        friction=0.5,
        local_damping=params["local_damping"],
        stiffness_scaling=fp.deposition.STIFFNESS_LAW,
    )


def _step_speed(radii, x, box, material, threads, steps):
    """Particle-steps per second of ``steps`` steps from rest (after 100 steps of warm-up)."""
    sim = dem.Simulation(radii, x, box=box, material=material, threads=threads)
    sim.step(100)
    t0 = time.perf_counter()
    sim.step(steps)
    return sim.n * steps / (time.perf_counter() - t0)


def settles(sizes, rounds, data, rows, settled_rows):
    for n in sizes:
        wall = {1: [], 2: []}
        steps = set()
        packing = None
        for _ in range(rounds):
            for threads in (1, 2):
                packing, seconds = _pack(n, threads)
                wall[threads].append(seconds)
                steps.add(packing.meta["steps"])
        if len(steps) != 1:
            raise RuntimeError(f"1 and 2 threads took different steps at n = {n}: {sorted(steps)}")
        (total,) = steps
        med = {k: float(np.median(v)) for k, v in wall.items()}
        data["settles"].append({"n": n, "steps": total, "wall_s": wall})
        rows.append([n, total, med[1], med[2], n * total / med[1], n * total / med[2], med[1] / med[2]])
        # the settled bed, restarted at rest
        material, k = _pack_material(), max(500, int(2e7 / n))
        speed = {1: [], 2: []}
        for _ in range(rounds):
            for threads in (1, 2):
                speed[threads].append(_step_speed(packing.radii, packing.centers, packing.box, material, threads, k))
        med = {t: float(np.median(v)) for t, v in speed.items()}
        data["settled"].append({"n": n, "steps": k, "psteps_per_s": speed})
        settled_rows.append([n, k, med[1], med[2], med[2] / med[1]])


def liggghts_bed(n, rounds, data, rows):
    """The settled equal-sphere bed in both codes, 1 and 2 workers each."""
    r, x, box = mono_scene(n)
    sim, p, _ = run_ours(r, x, box, 0.5, threads=1)
    settled = p.centers
    steps = max(1000, int(6e7 / n))
    speed = {"ours, 1 thread": [], "ours, 2 threads": [], "LIGGGHTS, 1 process": [], "LIGGGHTS, 2 processes": []}
    with tempfile.TemporaryDirectory() as work:
        for _ in range(rounds):
            for threads in (1, 2):
                speed[f"ours, {threads} thread{'s' * (threads > 1)}"].append(
                    _step_speed(r, settled, box, sim.material, threads, steps)
                )
            if shutil.which("liggghts"):
                for procs in (1, 2):
                    _, loop = run_liggghts(sim, settled, steps, work, processes=procs)
                    speed[f"LIGGGHTS, {procs} process{'es' * (procs > 1)}"].append(n * steps / loop)
    med = {k: float(np.median(v)) if v else float("nan") for k, v in speed.items()}
    data["liggghts_bed"] = {"n": n, "steps": steps, "settle_steps": sim.steps, "psteps_per_s": speed}
    serial = med["LIGGGHTS, 1 process"]
    for k, v in med.items():
        rows.append([k, v, v / serial])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one 1,000-grain settle, 1 round")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    rounds = 1 if args.quick else args.rounds
    data = {"settles": [], "settled": [], "rounds": rounds}
    rows, settled_rows, ligg_rows = [], [], []
    settles([1000] if args.quick else [1000, 2000, 4000], rounds, data, rows, settled_rows)
    liggghts_bed(1000 if args.quick else 4000, rounds, data, ligg_rows)
    md = [
        "Medians of alternating runs (1, 2, 1, 2, ...); the machine had nothing else running unless the "
        "load average above says otherwise.\n",
        "## Whole settles (`fp.pack`, D = 2.5, 1-8 mm, mu = 0.5, defaults)\n",
        table(
            ["n", "steps", "wall s, 1 thread", "wall s, 2 threads", "p-steps/s, 1", "p-steps/s, 2", "speed-up"], rows
        ),
        "\n## The settled fractal beds, restarted at rest\n",
        table(["n", "steps", "p-steps/s, 1 thread", "p-steps/s, 2 threads", "speed-up"], settled_rows),
        "\n## The LIGGGHTS settled bed (equal spheres, same springs, dt and steps)\n",
        table(["run", "particle-steps per second", "over LIGGGHTS serial"], ligg_rows),
    ]
    print(write_results("threads", data, "\n".join(md)))


if __name__ == "__main__":
    main()

"""The figures of the study at the paper's scale from what run.py has cached so far.

Finds the largest part of the ``full`` scale that is complete in ``study_cache.h5`` (the
fractal D values and seeds whose every friction is cached, the frictions whose beta beds are
cached for those seeds, the size ratios of the A sweep that are complete) and makes every
figure that part supports into ``docs/img/reproduction_full/``, computing nothing (a figure
whose cases are not all cached is skipped and named).  Figures 9 and 20 rerun three packings
to show their images and Figure 1b needs the map's beds: they are made only with ``--images``
and when the map is cached.  Writes ``scale.json`` there: the scale the figures stand for.

    python studies/paper_scale/report.py
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from fractalpore import study
from fractalpore.reproduce import (
    BEYOND_PAPER,
    FIGURES,
    SCALES,
    beta_cases,
    fractal_cases,
    map_cases,
    size_ratio_cases,
)

HERE = Path(__file__).resolve().parent
CACHE = HERE / "study_cache.h5"
OUT = HERE.parent.parent / "docs" / "img" / "reproduction_full"
FULL = SCALES["full"]


def cached(function, cases, keys) -> bool:
    return all(study.case_key(function, c) in keys for c in cases)


def complete_scale(keys):
    """The ``full`` scale cut down to what is cached, or None when not even one seed of a grid is."""
    one = replace(FULL, seeds=1)
    seeds = 0
    while seeds < FULL.seeds and any(
        cached(study.fractal_case, fractal_cases(one, seeds, D=[D]), keys) for D in FULL.D
    ):
        seeds += 1
    if seeds == 0:
        return None
    part = replace(FULL, seeds=seeds)
    D = tuple(d for d in FULL.D if cached(study.fractal_case, fractal_cases(part, 0, D=[d]), keys))
    mu = tuple(m for m in FULL.mu if cached(study.bidisperse_case, beta_cases(part, 0, mu=[m]), keys))
    ratios = tuple(r for r in FULL.size_ratios if cached(study.fractal_case, size_ratio_cases(FULL, 0, A=r[0]), keys))
    return replace(part, D=D, mu=mu, size_ratios=ratios)


class NotCached(RuntimeError):
    pass


def refuse_to_compute(function, todo, client, processes):
    """Stands in for the sweep's runner: a figure here may only read the cache."""
    if todo:
        raise NotCached(f"{len(todo)} case(s) of {function.__name__} not cached, e.g. {todo[0][1]}")
    return iter(())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", action="store_true", help="also Figures 9 and 20 (three packings rerun)")
    args = parser.parse_args()
    keys = set(study._read_cache(CACHE))
    sc = complete_scale(keys)
    if sc is None or not sc.D or not sc.mu:
        sys.exit("not one complete seed of the fractal grid and its beta beds is cached yet")
    sc = replace(sc, name="full (part run)")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "scale.json").write_text(json.dumps(sc.to_dict(), indent=1) + "\n")
    print(f"scale: D {sc.D}, mu {sc.mu}, {sc.seeds} seed(s), A sweep {[r[0] for r in sc.size_ratios]}")
    skip = set() if args.images else {"fig09_pore_structures", "fig20_segmentation"}
    if not cached(study.bidisperse_case, map_cases(sc, 0), keys):
        skip.add("fig01b_bidispersed_porosity")
    study._run = refuse_to_compute
    for name, figure in {**FIGURES, **BEYOND_PAPER}.items():
        if name in skip:
            print(f"{name}: skipped (it reruns packings, or the map is not cached)")
            continue
        try:
            for path in figure.make(sc, OUT, cache=CACHE):
                print(path)
        except NotCached as exc:
            print(f"{name}: skipped, {exc}")


if __name__ == "__main__":
    main()

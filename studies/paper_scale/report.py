"""The figures of the study at the paper's scale from what run.py has cached so far.

Finds the largest part of the ``full`` scale that is complete in ``study_cache.h5`` (the
fractal D values and seeds whose every friction is cached, the frictions whose beta beds are
cached for those seeds, the size ratios of the A sweep that are complete) and makes every
figure that part supports into ``docs/img/reproduction_full/``, computing nothing (a figure
whose cases are not all cached is skipped and named).  Figures 9 and 20 rerun three packings
to show their images and Figure 1b needs the map's beds: they are made only with ``--images``
and when the map is cached.  Writes ``scale.json`` there: the scale the figures stand for.

    PYTHONPATH=../frozen/src python studies/paper_scale/report.py

with the library of the commit that made the cache (run.py's ``STUDY_COMMIT``).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from run import check_library
from scipy.stats import linregress

from fractalpore import study, theory
from fractalpore.grains import FractalGradation
from fractalpore.laws import LAWS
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
    """The ``full`` scale cut down to what is cached, or None when not even one seed of a grid is.

    Of the seed counts cached, the one that keeps the most frictions complete (beta beds
    included), and of those the most seeds: a third seed that lacks one beta bed would
    otherwise drop a whole friction from every figure.
    """
    one = replace(FULL, seeds=1)
    seeds = 0
    while seeds < FULL.seeds and any(
        cached(study.fractal_case, fractal_cases(one, seeds, D=[D]), keys) for D in FULL.D
    ):
        seeds += 1
    best = None
    for count in range(seeds, 0, -1):
        part = _with_seeds(keys, count)
        if best is None or len(part.mu) > len(best.mu):
            best = part
    return best


def _with_seeds(keys, seeds):
    """The ``full`` scale at ``seeds`` seeds, cut down to the frictions and D values cached."""
    part = replace(FULL, seeds=seeds)
    # the frictions with their beta beds and at least two D values, then the D values every one of them has
    mu = tuple(
        m
        for m in FULL.mu
        if cached(study.bidisperse_case, beta_cases(part, 0, mu=[m]), keys)
        and sum(cached(study.fractal_case, fractal_cases(part, 0, D=[d], mu=[m]), keys) for d in FULL.D) >= 2
    )
    D = tuple(d for d in FULL.D if cached(study.fractal_case, fractal_cases(part, 0, D=[d], mu=list(mu)), keys))
    ratios = tuple(r for r in FULL.size_ratios if cached(study.fractal_case, size_ratio_cases(FULL, 0, A=r[0]), keys))
    return replace(part, D=D, mu=mu, size_ratios=ratios)


class NotCached(RuntimeError):
    pass


def refuse_to_compute(function, todo, client, processes):
    """Stands in for the sweep's runner: a figure here may only read the cache."""
    if todo:
        raise NotCached(f"{len(todo)} case(s) of {function.__name__} not cached, e.g. {todo[0][1]}")
    return iter(())


def _fmt(x, digits=4) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def summary(sc, stored: dict) -> str:
    """The tables of docs/reproduction.md's A = 8 section, in Markdown, from the cache and the figures' data."""
    lines = []
    t = study.sweep(study.fractal_case, fractal_cases(sc, 0), CACHE, progress=False)
    beta = json.loads((OUT / "fig06_beta.json").read_text())
    eq30 = json.loads((OUT / "fig08_porosity_law.json").read_text())
    predicted = np.asarray(eq30["comparison"]["predicted"])
    rcp = {D: 1.0 - theory.random_close_packing(FractalGradation(D, 1.0, sc.A)) for D in sc.D}
    lines += [
        f"Fractal beds, A = {sc.A:g}: interior porosity (mean +- sd over {sc.seeds} seed(s)); Eq. 30 with the "
        "phi1 and beta of the beta beds; 1 - phi_RCP of the gradation (no fit)",
        "",
        "| D | grains | " + " | ".join(f"mu = {m:g}" for m in sc.mu) + " | 1 - phi_RCP |",
        "|---|---|" + "---|" * len(sc.mu) + "---|",
    ]
    for D in sc.D:
        cells = []
        for mu in sc.mu:
            rows = np.flatnonzero((t["D"] == D) & (t["mu"] == mu))
            p = t["porosity"][rows]
            sd = f" +- {p.std(ddof=1):.4f}" if p.size > 1 else ""
            cells.append(f"{p.mean():.4f}{sd} (Eq. 30: {predicted[rows].mean():.4f})")
        grains = t["grains"][t["D"] == D]
        span = f"{int(grains.min()):,}" + (f"-{int(grains.max()):,}" if grains.max() > grains.min() else "")
        lines.append(f"| {D:g} | {span} | " + " | ".join(cells) + f" | {rcp[D]:.4f} |")
    lines += ["", "D effect: least-squares slope d phi / d D over every bed of the table, +- its standard error", ""]
    lines += [
        "| mu | slope | porosity 2.1 -> 2.9 | mean seed sd of a case | phi1 | beta (+- se) | whole bed 2.1 -> 2.9 |"
    ]
    lines += ["|---|---|---|---|---|---|---|"]
    for mu in sc.mu:
        rows = t["mu"] == mu
        x, y = t["D"][rows], t["porosity"][rows]
        line = linregress(x, y)
        sd = [t["porosity"][rows & (t["D"] == D)].std(ddof=1) for D in sc.D] if sc.seeds > 1 else [np.nan]
        ends = [y[x == D].mean() for D in (min(sc.D), max(sc.D))]
        bed = [t["bed_porosity"][rows][x == D].mean() for D in (min(sc.D), max(sc.D))]
        b = beta["beta"][str(mu)]
        lines.append(
            f"| {mu:g} | {line.slope:+.4f} +- {line.stderr:.4f} | {ends[0]:.4f} -> {ends[1]:.4f} | "
            f"{_fmt(float(np.mean(sd)))} | {beta['phi1'][str(mu)]:.4f} | "
            f"{b['beta']:+.4f} +- {b['stderr']:.4f} | {bed[0]:.4f} -> {bed[1]:.4f} |"
        )
    c = eq30["comparison"]
    lines += [
        "",
        f"Eq. 30 against the beds: R^2 {c['r2']:.3f} ({c['r2_valid']:.3f} outside mu < 0.3, D > 2.6); "
        f"mean measured - predicted {c['bias_valid']:+.4f} outside, {_fmt(c['bias_failure'], 4)} inside.",
        "",
    ]
    laws = []
    for file, keys_ in (
        ("fig11_12_box_dimension.json", ("eq34_refit",)),
        ("fig13_14_15_lacunarity.json", ("eq37", "eq38")),
        ("fig16_17_succolarity.json", ("eq42",)),
        ("fig23_24_25_weibull.json", ("eq45", "eq46")),
    ):
        path = OUT / file
        if path.exists():
            d = json.loads(path.read_text())
            laws += [d[k] for k in keys_ if isinstance(d.get(k), dict)]
    lines += ["| law | paper R^2 | ours: intercept + slope x | R^2 | RMSE | n |", "|---|---|---|---|---|---|"]
    for law in laws:
        paper = LAWS[law["equation"]]
        lines.append(
            f"| {law['equation']} ({law['regressor']}) | {paper.r2_text().replace('-', 'not given')} | "
            f"{law['intercept']:.4g} + {law['slope']:.4g} x | {law['r2']:.3f} | {law['rmse']:.3g} | {law['n']} |"
        )
    extra = {}
    for file in ("fig10_box_counting.json", "fig11_12_box_dimension.json", "fig21_22_pore_size.json"):
        if (OUT / file).exists():
            extra[file] = json.loads((OUT / file).read_text())
    if "fig11_12_box_dimension.json" in extra:
        d = extra["fig11_12_box_dimension.json"]
        lines += [
            "",
            f"D_bc {d['D_bc_range'][0]:.3f}-{d['D_bc_range'][1]:.3f}, box-counting R^2 >= {d['D_bc_r2_min']:.4f}; "
            f"Eq. 33 R^2 {d['eq33_r2']:.2f}; Eq. 34 with the paper's coefficients R^2 {d['eq34_paper_r2']:.2f}",
        ]
    if "fig21_22_pore_size.json" in extra:
        w = extra["fig21_22_pore_size.json"]["weibull_r2"]
        lines += [
            f"Weibull R^2 per curve: min {w['min']:.4f}, median {w['median']:.4f}, "
            f"{w['share_above_0.999']:.0%} above 0.999 of {w['n']}"
        ]
    spread = {}
    for case in stored.values():
        p = case["params"]
        if "D" in p and p.get("A") == sc.A and p.get("size") == sc.size:
            spread.setdefault((p["D"], p["mu"]), []).append(case["result"]["porosity"])
    pairs = {k: np.std(v, ddof=1) for k, v in spread.items() if len(v) > 1}
    if pairs:
        sd = np.array(list(pairs.values()))
        lines += [
            "",
            f"Seed spread of the interior porosity where more than one seed is cached ({len(pairs)} cases): "
            f"sd {sd.mean():.4f} on average, {sd.max():.4f} at most "
            f"({', '.join(f'D {d:g} mu {m:g}: {s:.4f}' for (d, m), s in sorted(pairs.items()))})",
        ]
    cols = ("overlap", "max_overlap"), ("steps", "steps"), ("coordination", "coordination"), ("pack s", "time_pack")
    lines += ["", "Per bed: " + "; ".join(f"{name} {t[c].min():.4g}-{t[c].max():.4g}" for name, c in cols)]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", action="store_true", help="also Figures 9 and 20 (three packings rerun)")
    args = parser.parse_args()
    check_library()  # the cache's keys are those of the library that made it
    stored = study._read_cache(CACHE)  # read once: what is cached, and the seed spread
    keys = set(stored)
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
    (OUT / "summary.md").write_text(summary(sc, stored))
    print(OUT / "summary.md")


if __name__ == "__main__":
    main()

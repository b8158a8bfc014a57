"""The study at the paper's scale (issue 15), run in the background in blocks, resumable.

Every case goes through :func:`fractalpore.study.sweep` into ``study_cache.h5`` beside this
file (numbers and curves, no images).  The cases are taken in the order of :func:`chunks`, the
one that gives usable results first: one seed of the coarse grid (D = 2.1, 2.3, ..., 2.9)
with its beta beds, then the cheap end of the A sweep, then the other seeds, then the fine D
values, A = 16 and the Figure 1b map.  Each chunk is split into blocks of ``--block`` cases;
after each block the cache and ``log.jsonl`` are committed (``--commit``), so a run that is
stopped loses at most the block in progress, and the next run starts where it stopped
(cached cases are never recomputed).  No new block starts after ``--stop-at``.

Run from the repository root, with the library imported from a worktree of its own that no
one edits meanwhile (the workers import the library afresh for every block, and a case's cache
key holds the code of its case function, not of the whole library)::

    git worktree add --detach ../frozen HEAD
    PYTHONPATH=../frozen/src NUMBA_NUM_THREADS=1 nohup python studies/paper_scale/run.py \\
        --processes 2 --commit --stop-at 20:05 > /tmp/study.out 2>&1 &

Two worker processes of one thread each keep both cores busy through the whole case (DEM and
image); one process with two threads gains only 1.3-1.6x on a bed of a few thousand grains
(benchmarks/results/dem_defaults.md).
The budget is in BUDGET.md; what was run is in log.jsonl and the cache.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import resource
import subprocess
import time
from dataclasses import replace
from pathlib import Path

from fractalpore import study
from fractalpore.reproduce import SCALES, beta_cases, fractal_cases, map_cases, size_ratio_cases

HERE = Path(__file__).resolve().parent
CACHE = HERE / "study_cache.h5"
LOG = HERE / "log.jsonl"
FULL = SCALES["full"]
ONE_SEED = replace(FULL, seeds=1)  # the case builders take seeds seed, seed + 1, ...: one at a time here
COARSE_D = (2.1, 2.3, 2.5, 2.7, 2.9)
FINE_D = (2.2, 2.4, 2.6, 2.8)


def chunks() -> list[tuple[str, object, list[dict]]]:
    """(name, case function, cases) in the order they run."""
    out = []
    for seed in range(FULL.seeds):
        coarse = fractal_cases(ONE_SEED, seed, D=COARSE_D)
        out.append((f"fractal A=8 coarse D, seed {seed}", study.fractal_case, coarse))
        out.append((f"beta beds, seed {seed}", study.bidisperse_case, beta_cases(ONE_SEED, seed)))
        if seed == 0:
            out.append(("A sweep, A = 2 and 4", study.fractal_case, size_ratio_cases(FULL, 0, A=(2.0, 4.0))))
    for seed in range(FULL.seeds):
        out.append((f"fractal A=8 fine D, seed {seed}", study.fractal_case, fractal_cases(ONE_SEED, seed, D=FINE_D)))
    out.append(("A sweep, A = 16", study.fractal_case, size_ratio_cases(FULL, 0, A=16.0)))
    out.append(("Figure 1b map", study.bidisperse_case, map_cases(FULL, 0)))
    return out


def cached_keys() -> set[str]:
    return set(study._read_cache(CACHE)) if CACHE.exists() else set()


def commit(message: str) -> None:
    """Commit the cache and the log only (other work in the tree is left alone); retry while
    another commit holds the index."""
    root = HERE.parent.parent
    paths = [str(CACHE.relative_to(root)), str(LOG.relative_to(root))]
    for _ in range(30):
        add = subprocess.run(["git", "-C", str(root), "add", "--", *paths], capture_output=True, text=True)
        if add.returncode == 0:
            done = subprocess.run(
                ["git", "-C", str(root), "commit", "-q", "-m", message, "--", *paths], capture_output=True, text=True
            )
            if done.returncode == 0 or "nothing to commit" in done.stdout + done.stderr:
                return
        time.sleep(5)
    print(f"could not commit: {add.stderr} {done.stderr if add.returncode == 0 else ''}", flush=True)


def cpu_seconds() -> float:
    """CPU time of this process and its finished children (the worker pool's)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--block", type=int, default=6, help="cases between two commits (default 6)")
    parser.add_argument("--stop-at", default=None, help="HH:MM (UTC, today): start no block after it")
    parser.add_argument("--commit", action="store_true", help="git commit the cache and the log after each block")
    parser.add_argument("--list", action="store_true", help="list the chunks, their sizes and what is cached; exit")
    args = parser.parse_args()
    stop = None
    if args.stop_at:
        h, m = map(int, args.stop_at.split(":"))
        stop = dt.datetime.now(dt.timezone.utc).replace(hour=h, minute=m, second=0, microsecond=0)
    for name, function, cases in chunks():
        have = cached_keys()
        todo = [c for c in cases if study.case_key(function, c) not in have]
        print(f"{name}: {len(cases) - len(todo)}/{len(cases)} cached", flush=True)
        if args.list or not todo:
            continue
        for start in range(0, len(todo), args.block):
            if stop is not None and dt.datetime.now(dt.timezone.utc) >= stop:
                print(f"stop time {args.stop_at} reached; the next run resumes here", flush=True)
                return
            block = todo[start : start + args.block]
            wall, cpu = time.perf_counter(), cpu_seconds()
            table = study.sweep(function, block, CACHE, processes=args.processes, progress=False)
            record = {
                "chunk": name,
                "cases": block,
                "finished_utc": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
                "wall_s": round(time.perf_counter() - wall, 1),
                "cpu_s": round(cpu_seconds() - cpu, 1),
                "processes": args.processes,
                "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "all"),
                "load_1min": round(os.getloadavg()[0], 2),
                "time_pack_s": [round(float(t), 1) for t in table["time_pack"]],
            }
            with open(LOG, "a") as f:
                f.write(json.dumps(record) + "\n")
            print(f"  {len(block)} cases in {record['wall_s']} s wall, {record['cpu_s']} CPU-s", flush=True)
            if args.commit:
                commit(f"study at the paper's scale: {name}, {len(block)} more cases cached ({record['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()

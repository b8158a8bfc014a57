"""The study at the paper's scale (issue 15), run in the background in blocks, resumable.

Every case goes through :func:`fractalpore.study.sweep` into ``study_cache.h5`` beside this
file (numbers and curves, no images).  The cases are taken in the order of :func:`chunks`, the
one that gives usable results first: one friction at a time, with the fractal beds of the
coarse grid (D = 2.1, 2.3, ..., 2.9) and the beta beds Eq. 30 needs at it, for one seed, then
the next seeds; then the Figure 1b map, A = 16, the fine D values and the A sweep's other
seeds.  Each worker process appends the case it finished to the cache (under the cache's lock)
and the driver logs it to ``log.jsonl``; every ``--commit-every`` minutes both are committed
(``--commit``), so a run that is stopped loses only the cases in progress, and the next run
starts where it stopped (cached cases are never recomputed; a case whose last attempt failed is
skipped unless ``--retry-failed``).  After ``--stop-at`` no case starts beyond the one already
queued for each worker.

Run from the repository root, with the library imported from a worktree of its own that no
one edits meanwhile, made at the commit the cache was made with (``STUDY_COMMIT``: a case's
key holds its case function's code and ``deposition.PACKING_REVISION``, not the whole
library's code; main has since moved to packing revision 2, whose beds are other samples of
the same protocol, so it neither finds these cases nor may add to them)::

    git worktree add --detach ../frozen b2929ab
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
import subprocess
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import replace
from pathlib import Path

from fractalpore import deposition, study
from fractalpore.reproduce import SCALES, beta_cases, fractal_cases, map_cases, size_ratio_cases

HERE = Path(__file__).resolve().parent
CACHE = HERE / "study_cache.h5"
LOG = HERE / "log.jsonl"
FULL = SCALES["full"]
ONE_SEED = replace(FULL, seeds=1)  # the case builders take seeds seed, seed + 1, ...: one at a time here
#: The commit whose library made every case of the cache, and its packing revision (1: the
#: revision before ``deposition.PACKING_REVISION`` existed).
STUDY_COMMIT = "b2929ab"
STUDY_PACKING_REVISION = 1
COARSE_D = (2.1, 2.3, 2.5, 2.7, 2.9)
FINE_D = (2.2, 2.4, 2.6, 2.8)


#: The order of the frictions: the study's typical one first, the costly frictionless beds
#: (3-4x the steps of a frictional bed) last.
FRICTION_ORDER = (0.5, 0.1, 0.7, 0.3, 0.0)


def chunks() -> list[tuple[str, object, list[dict]]]:
    """(name, case function, cases) in the order they run.

    One friction at a time, each with everything Eq. 30 needs at it: the fractal beds of the
    coarse grid and the beta beds (phi1 and beta), so that a run stopped anywhere leaves
    complete frictions; the A sweep's cheap end (A = 2, 4) beside its two frictions.
    """
    out = []
    for seed in range(FULL.seeds):
        for mu in FRICTION_ORDER:
            coarse = fractal_cases(ONE_SEED, seed, D=COARSE_D, mu=[mu])
            out.append((f"seed {seed}, mu = {mu:g}: fractal beds, coarse D", study.fractal_case, coarse))
            out.append(
                (f"seed {seed}, mu = {mu:g}: beta beds", study.bidisperse_case, beta_cases(ONE_SEED, seed, mu=[mu]))
            )
            if seed == 0 and mu in FULL.size_ratio_mu:
                cheap = [c for c in size_ratio_cases(FULL, 0, A=(2.0, 4.0)) if c["mu"] == mu]
                out.append((f"A sweep, A = 2 and 4, mu = {mu:g}", study.fractal_case, cheap))
    # The map and A = 16 before the fine D values: each is a result of its own (a figure),
    # where a fine D value only refines the coarse grid's slopes.
    out.append(("Figure 1b map", study.bidisperse_case, map_cases(FULL, 0)))
    out.append(("A sweep, A = 16", study.fractal_case, size_ratio_cases(FULL, 0, A=16.0)))
    for seed in range(FULL.seeds):
        out.append((f"seed {seed}: fractal beds, fine D", study.fractal_case, fractal_cases(ONE_SEED, seed, D=FINE_D)))
    # Past the one seed of the A sweep: a second at A = 16, the largest beds first (the
    # frictionless D = 2.9 bed alone takes 3,500 s), so that two workers end about together;
    # then the cheap A = 2 and 4 at the other seeds.
    big = sorted(size_ratio_cases(FULL, 1, A=16.0), key=lambda c: (-c["D"], c["mu"]))
    out.append(("A sweep, A = 16, seed 1", study.fractal_case, big))
    for seed in range(1, FULL.seeds):
        cheap = size_ratio_cases(FULL, seed, A=(2.0, 4.0))
        out.append((f"A sweep, A = 2 and 4, seed {seed}", study.fractal_case, cheap))
    return out


def failed_keys() -> set[str]:
    """Keys of the cases whose last attempt in the log failed.  A case is deterministic (its
    seed fixes every step), so rerunning one that failed fails the same way after the same
    cost; ``--retry-failed`` runs them anyway (after a change that should cure them)."""
    last = {}
    if LOG.exists():
        for line in LOG.read_text().splitlines():
            record = json.loads(line)
            function = getattr(study, record["function"])
            last[study.case_key(function, record["case"])] = "error" in record
    return {key for key, failed in last.items() if failed}


def check_library() -> None:
    """Exit unless the library imported is the one the cache was made with."""
    revision = getattr(deposition, "PACKING_REVISION", 1)
    if revision != STUDY_PACKING_REVISION:
        raise SystemExit(
            f"this library packs at revision {revision}; the study's cache was made at revision "
            f"{STUDY_PACKING_REVISION}: run with PYTHONPATH=<a worktree of commit {STUDY_COMMIT}>/src"
        )


def run_case(function, case: dict) -> dict:
    """One case in a worker process, appended to the cache there (under the cache's lock)."""
    start = time.perf_counter()
    table = study.sweep(function, [case], CACHE, progress=False)
    return {
        "wall_s": round(time.perf_counter() - start, 1),
        "time_pack_s": round(float(table["time_pack"][0]), 1),
        "porosity": float(table["porosity"][0]),
    }


def commit(message: str) -> None:
    """Commit the cache and the log only (other work in the tree is left alone); retry while
    another commit holds the index."""
    root = HERE.parent.parent
    paths = [str(CACHE.relative_to(root)), str(LOG.relative_to(root))]
    why = ""
    for _ in range(30):
        add = subprocess.run(["git", "-C", str(root), "add", "--", *paths], capture_output=True, text=True)
        why = add.stderr
        if add.returncode == 0:
            done = subprocess.run(
                ["git", "-C", str(root), "commit", "-q", "-m", message, "--", *paths], capture_output=True, text=True
            )
            if done.returncode == 0 or "nothing to commit" in done.stdout + done.stderr:
                return
            why = done.stdout + done.stderr
        time.sleep(5)
    print(f"could not commit the cache (the next commit takes it): {why.strip()}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--commit-every", type=float, default=10.0, help="minutes between commits (default 10)")
    parser.add_argument("--stop-at", default=None, help="HH:MM (UTC, today): start no case after it")
    parser.add_argument("--commit", action="store_true", help="git commit the cache and the log as cases finish")
    parser.add_argument("--list", action="store_true", help="list the chunks, their sizes and what is cached; exit")
    parser.add_argument("--retry-failed", action="store_true", help="rerun the cases whose last attempt failed")
    args = parser.parse_args()
    check_library()
    stop = None
    if args.stop_at:
        h, m = map(int, args.stop_at.split(":"))
        stop = dt.datetime.now(dt.timezone.utc).replace(hour=h, minute=m, second=0, microsecond=0)
    have = set(study._read_cache(CACHE)) if CACHE.exists() else set()
    failed = set() if args.retry_failed else failed_keys()
    todo = []
    for name, function, cases in chunks():
        keys = [study.case_key(function, c) for c in cases]
        missing = [(c, key) for c, key in zip(cases, keys) if key not in have]
        run = [c for c, key in missing if key not in failed]
        skipped = len(missing) - len(run)
        note = f", {skipped} failed before and skipped (--retry-failed runs them)" if skipped else ""
        print(f"{name}: {len(cases) - len(missing)}/{len(cases)} cached{note}", flush=True)
        todo += [(name, function, c) for c in run]
    if args.list or not todo:
        return
    last_commit, finished = time.monotonic(), 0
    with ProcessPoolExecutor(max_workers=args.processes) as pool:
        futures = {pool.submit(run_case, function, case): (name, function, case) for name, function, case in todo}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=30, return_when=FIRST_COMPLETED)
            for future in done:
                if future.cancelled():  # (its name must not label the next commit)
                    continue
                name, function, case = futures[future]
                record = {
                    "chunk": name,
                    "function": function.__name__,
                    "case": case,
                    "finished_utc": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
                    "load_1min": round(os.getloadavg()[0], 2),
                    "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "all"),
                }
                try:
                    record.update(future.result())
                except Exception as exc:  # a case that fails is logged and left for a rerun, not fatal
                    record["error"] = f"{type(exc).__name__}: {exc}"
                with open(LOG, "a") as f:
                    f.write(json.dumps(record) + "\n")
                finished += 1
                print(f"  {name}: {case}: {record.get('error') or str(record['wall_s']) + ' s'}", flush=True)
            if stop is not None and dt.datetime.now(dt.timezone.utc) >= stop:
                cancelled = sum(f.cancel() for f in pending)
                if cancelled:
                    print(f"stop time {args.stop_at}: {cancelled} cases not started; the next run resumes", flush=True)
                stop = None
            if args.commit and finished and (time.monotonic() - last_commit > 60 * args.commit_every or not pending):
                commit(f"study at the paper's scale: {finished} more cases cached (up to {name})")
                last_commit, finished = time.monotonic(), 0


if __name__ == "__main__":
    main()

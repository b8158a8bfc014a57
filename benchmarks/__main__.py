"""Run every benchmark, one after another, then gather their results into RESULTS.md.

    python -m benchmarks                 # all of them (tens of minutes)
    python -m benchmarks --quick         # small sizes: a smoke run of the harness
    python -m benchmarks voxelize dem    # only these topics
    python -m benchmarks --collect       # only rebuild RESULTS.md from results/*.md

Each benchmark is a module ``bench_<topic>.py`` beside this file with ``main(argv)``; it writes
``results/<topic>.json`` and ``results/<topic>.md``.  Benchmarks run one at a time (the machine
has two cores; two heavy runs at once would spoil both).
"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path

from ._common import RESULTS, machine

HERE = Path(__file__).resolve().parent


def topics() -> list[str]:
    return sorted(p.stem.removeprefix("bench_") for p in HERE.glob("bench_*.py"))


def collect() -> Path:
    """Write RESULTS.md: the machine, then every results/<topic>.md in topic order."""
    info = machine()
    parts = [
        "# fractalpore benchmark results",
        "",
        "Gathered by `python -m benchmarks`; each section below was written by its benchmark, which names the",
        "machine and versions it ran on. Peer tools are installed by the benchmarks themselves and run in the",
        "same process as ours.",
        "",
        f"Collected {info['date']} on {info['cpu']} ({info['cores']} cores).",
        "",
    ]
    for topic in topics():
        md = RESULTS / f"{topic}.md"
        if md.exists():
            # one level down, so that each topic is a section of RESULTS.md
            text = "\n".join("#" + line if line.startswith("#") else line for line in md.read_text().splitlines())
            parts += [text, ""]
        else:
            parts += [f"## {topic}", "", "not run yet", ""]
    path = HERE / "RESULTS.md"
    path.write_text("\n".join(parts))
    return path


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description="Run the fractalpore benchmarks")
    ap.add_argument("topics", nargs="*", help=f"which to run (default all: {', '.join(topics())})")
    ap.add_argument("--quick", action="store_true", help="small sizes, for a smoke run")
    ap.add_argument("--collect", action="store_true", help="only rebuild RESULTS.md")
    args = ap.parse_args(argv)
    if not args.collect:
        chosen = args.topics or topics()
        unknown = sorted(set(chosen) - set(topics()))
        if unknown:
            ap.error(f"unknown benchmark(s) {unknown}; known: {topics()}")
        for topic in chosen:
            t0 = time.perf_counter()
            print(f"== {topic}", flush=True)
            module = importlib.import_module(f"benchmarks.bench_{topic}")
            module.main(["--quick"] if args.quick else [])
            print(f"== {topic}: {time.perf_counter() - t0:.0f} s", flush=True)
    print(f"wrote {collect()}")


if __name__ == "__main__":
    main()

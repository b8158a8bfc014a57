"""What every benchmark shares: the machine's description, median timing, peer installs, results.

Each benchmark module ``benchmarks/bench_<topic>.py`` has a ``main(argv=None)`` that measures,
then calls :func:`write_results` to put ``results/<topic>.json`` (machine-readable) and
``results/<topic>.md`` (the tables a person reads) beside this file.
"""

from __future__ import annotations

import datetime
import importlib
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict:
    """The machine and versions a figure was measured on."""
    import numba

    import fractalpore

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        mem_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError, AttributeError):
        mem_gb = float("nan")
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gib": round(mem_gb, 1),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "numba_threads": numba.get_num_threads(),
        "fractalpore": fractalpore.__version__,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


def median_time(fn: Callable[[], object], repeats: int = 5, warmup: int = 1) -> tuple[float, list[float]]:
    """Median wall time of ``fn()`` over ``repeats`` runs after ``warmup`` untimed runs (compilation)."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), times


def ensure_peer(module: str, pip_name: str | None = None):
    """Import a peer tool, installing it from PyPI first if needed (never a library dependency)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", pip_name or module], check=True)
        importlib.invalidate_caches()
        return importlib.import_module(module)


def peak_rss_gib() -> float:
    """Peak resident memory of this process so far, GiB (Linux ru_maxrss is in KiB)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def write_results(topic: str, data: dict, markdown: str) -> Path:
    """Write results/<topic>.json and results/<topic>.md (the machine named at the top)."""
    RESULTS.mkdir(exist_ok=True)
    info = machine()
    payload = {"topic": topic, "machine": info, **data}
    (RESULTS / f"{topic}.json").write_text(json.dumps(payload, indent=2, default=float) + "\n")
    head = (
        f"# {topic}\n\nMeasured {info['date']} on {info['cpu']} ({info['cores']} cores, "
        f"{info['memory_gib']} GiB), Python {info['python']}, numpy {info['numpy']}, numba {info['numba']} "
        f"({info['numba_threads']} threads), fractalpore {info['fractalpore']}.\n\n"
    )
    path = RESULTS / f"{topic}.md"
    path.write_text(head + markdown.strip() + "\n")
    return path


def table(header: list[str], rows: list[list]) -> str:
    """A markdown table."""
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)

"""The report folder a person reads: summary.json, the HDF5 data, PNG figures and report.html.

The folder is built in a temporary sibling folder and renamed into place only when complete,
so a failure never leaves a partial report behind and never touches an existing one.
"""

from __future__ import annotations

import contextlib
import html
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator

import numpy as np

__all__ = ["report_folder", "write_summary", "write_html", "free_folder_name"]


def free_folder_name(base: Path) -> Path:
    """``base`` if it does not exist yet, else ``base-1``, ``base-2``, ... (nothing is overwritten)."""
    base = Path(base)
    if not base.exists():
        return base
    k = 1
    while (candidate := base.with_name(f"{base.name}-{k}")).exists():
        k += 1
    return candidate


@contextlib.contextmanager
def report_folder(out: Path) -> Iterator[Path]:
    """Yield a temporary folder beside ``out``; rename it to ``out`` when the block succeeds.

    Raises
    ------
    FileExistsError
        If ``out`` already exists (reports are never overwritten).
    PermissionError
        If the parent folder cannot be written.
    """
    out = Path(out)
    if out.exists():
        raise FileExistsError(f"the output folder {out} already exists; choose another --out")
    parent = out.parent if str(out.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    if not os.access(parent, os.W_OK):
        raise PermissionError(f"cannot write in {parent}")
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".part", dir=parent))
    try:
        yield tmp
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        if not np.isfinite(v):
            raise ValueError(f"refusing to write a non-finite number ({v}) into summary.json")
        return v
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_summary(folder: Path, summary: dict) -> Path:
    """Write summary.json (strict JSON: a NaN or inf anywhere is an error, not a silent null)."""
    path = Path(folder) / "summary.json"
    path.write_text(json.dumps(_jsonable(summary), indent=2, allow_nan=False) + "\n")
    return path


def write_html(folder: Path, title: str, rows: list[tuple[str, str, str]], figures: list[tuple[str, str]], notes: list[str]) -> Path:
    """Write report.html: a table of (quantity, value, unit/comment) rows, then the figures.

    ``figures`` are (file name relative to the folder, caption).
    """
    esc = html.escape
    table = "\n".join(f"<tr><td>{esc(a)}</td><td>{esc(b)}</td><td>{esc(c)}</td></tr>" for a, b, c in rows)
    figs = "\n".join(
        f'<figure><img src="{esc(name)}" alt="{esc(caption)}"><figcaption>{esc(caption)}</figcaption></figure>'
        for name, caption in figures
    )
    note_html = "\n".join(f"<li>{esc(n)}</li>" for n in notes)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td {{ border-bottom: 1px solid #ddd; padding: 0.25em 0.8em; }}
td:nth-child(2) {{ text-align: right; font-variant-numeric: tabular-nums; }}
figure {{ display: inline-block; width: 48%; margin: 0.5em 0.5%; vertical-align: top; }}
figure img {{ width: 100%; }}
figcaption {{ font-size: 0.9em; color: #555; }}
</style></head>
<body>
<h1>{esc(title)}</h1>
<table>
{table}
</table>
<ul>
{note_html}
</ul>
{figs}
</body></html>
"""
    path = Path(folder) / "report.html"
    path.write_text(page)
    return path

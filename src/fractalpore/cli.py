"""The ``fractalpore`` command.

Exit status: 0 on success; 2 on bad arguments or unusable input (the message names the
argument); 1 on a failure of the computation (no traceback unless ``--debug``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["main"]

# The embedded default of the main job: an interior cube of 2.5 d_max (20 d_min) imaged at
# 160^3, so d_min spans 8 voxels (about 2,600 grains; the packing is most of the run time:
# 4,300 grains at 3 d_max took 20 min on the loaded 2-core machine, docs/cli.md).  --full is
# the paper's scale: 512^3 with d_min at 8 voxels, an interior of 8 d_max (about 51,000 grains).
DEFAULT_SIZE = 2.5
DEFAULT_VOXELS = 160
FULL_SIZE = 8.0
FULL_VOXELS = 512


def _bounded(low, high, low_open=True, high_open=True, kind=float):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a {'number' if kind is float else 'whole number'}, got {text!r}") from None
        ok_low = low is None or (value > low if low_open else value >= low)
        ok_high = high is None or (value < high if high_open else value <= high)
        if not (ok_low and ok_high):
            left = "(" if low_open else "["
            right = ")" if high_open else "]"
            raise argparse.ArgumentTypeError(
                f"must be in {left}{'-inf' if low is None else low}, {'inf' if high is None else high}{right}, got {text}"
            )
        return value

    return parse


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fractalpore",
        description="Pack grain-size fractal granular materials and measure their pore structure (Liu & Jeng 2019).",
    )
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--out", type=Path, default=None, help="report folder to create (default: ./fractalpore-report, numbered if taken)")
    common.add_argument("--quiet", action="store_true", help="no progress bars, only the final line")
    common.add_argument("--debug", action="store_true", help="show the traceback of a failure")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", parents=[common], help="the main job: pack, image and analyse one material")
    run.add_argument("--D", type=_bounded(0.0, 3.0), default=2.5, help="number-size fractal dimension, 0 < D < 3 (default 2.5)")
    run.add_argument("--A", type=_bounded(1.0, 50.0, high_open=False), default=8.0, help="size ratio d_max/d_min, 1 < A <= 50 (default 8)")
    run.add_argument("--friction", type=_bounded(0.0, 10.0, low_open=False), default=0.5, help="grain friction coefficient mu >= 0 (default 0.5)")
    run.add_argument("--size", type=_bounded(2.5, 50.0, low_open=False, high_open=False), default=None, help=f"edge of the imaged interior cube in d_max, 2.5..50 (default {DEFAULT_SIZE:g}, {FULL_SIZE:g} with --full)")
    run.add_argument("--voxels", type=_bounded(8, 2048, low_open=False, high_open=False, kind=int), default=None, help=f"voxels along the x and y edges of the imaged interior (default {DEFAULT_VOXELS}, {FULL_VOXELS} with --full)")
    run.add_argument("--grains", type=_bounded(2, None, low_open=False, kind=int), default=None, help="number of grains (default: enough for a bed 4.5 d_max higher than --size)")
    run.add_argument("--d-min", type=_bounded(0.0, None), default=1e-4, help="smallest grain diameter in metres, sets the unit of pore sizes and suction (default 1e-4)")
    run.add_argument("--full", action="store_true", help=f"paper scale: {FULL_VOXELS}^3 image of an interior of {FULL_SIZE:g} d_max (about an hour)")
    run.add_argument("--seed", type=_bounded(0, None, low_open=False, kind=int), default=0, help="random seed of sampling and packing (default 0)")
    run.set_defaults(func=_cmd_run)

    analyze = sub.add_parser("analyze", parents=[common], help="analyse a binary pore image (HDF5, TIFF stack or .npy)")
    analyze.add_argument("image", type=Path, help="the image file; True/1/255 = pore")
    analyze.add_argument("--voxel-size", type=_bounded(0.0, None), default=None, help="voxel edge length in metres (default: from the file; without one, lengths stay in voxels and no SWCC is implied)")
    analyze.add_argument("--dataset", default=None, help="HDF5 dataset holding the image (default: 'image' or the only 3D dataset)")
    analyze.set_defaults(func=_cmd_analyze)
    return parser


def main(argv=None) -> int:
    from ._fitting import FitError

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its message
        return int(exc.code or 0)
    try:
        return args.func(args)
    except (ValueError, TypeError, FileNotFoundError, FileExistsError, PermissionError, IsADirectoryError) as exc:
        if args.debug:
            raise
        print(f"fractalpore {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (FitError, RuntimeError, MemoryError, OSError) as exc:
        if args.debug:
            raise
        print(f"fractalpore {args.command}: failed: {exc} (run with --debug for the traceback)", file=sys.stderr)
        return 1


def _out_folder(args) -> Path:
    from .report import free_folder_name

    # an existing --out is refused by report_folder before any work is done
    return args.out if args.out is not None else free_folder_name(Path("fractalpore-report"))


def _cmd_run(args) -> int:
    from . import __version__
    from .analysis import run_material
    from .io import save_image
    from .report import report_folder

    out = _out_folder(args)
    size = args.size or (FULL_SIZE if args.full else DEFAULT_SIZE)
    voxels = args.voxels or (FULL_VOXELS if args.full else DEFAULT_VOXELS)
    progress = not args.quiet and sys.stderr.isatty()
    t0 = time.perf_counter()
    with report_folder(out) as folder:
        result = run_material(D=args.D, A=args.A, friction=args.friction, size=size, voxels=voxels, seed=args.seed,
                              d_min=args.d_min, n=args.grains, progress=progress)
        result.packing.save(folder / "packing.h5")
        save_image(folder / "pores.h5", result.image, voxel_size=result.analysis.voxel_size)
        parameters = {"D": args.D, "A": args.A, "friction": args.friction, "size_dmax": size, "voxels": voxels,
                      "grains": result.packing.n, "d_min_m": args.d_min, "seed": args.seed}
        summary = {
            "fractalpore_version": __version__,
            "command": "run",
            "parameters": parameters,
            "units": {"lengths": "m", "suction": "Pa", "times": "s"},
            **result.to_dict(),
        }
        _write_report(folder, summary, result.analysis, result.image, title=f"fractalpore run: D = {args.D}, A = {args.A}, mu = {args.friction}",
                      extra_rows=[("exact porosity of the imaged region", f"{result.exact_porosity:.4f}", "from sphere geometry"),
                                  ("grains", str(result.packing.n), ""),
                                  *_paper_laws(args.D, args.friction, result.exact_porosity, result.analysis)])
    print(f"fractalpore run: {result.packing.n} grains packed, {'x'.join(map(str, result.image.shape))} image analysed "
               f"in {time.perf_counter() - t0:.0f} s; porosity {result.analysis.porosity:.4f}; report in {out}/report.html")
    return 0


def _cmd_analyze(args) -> int:
    from . import __version__
    from .analysis import analyze_image
    from .io import load_image
    from .report import report_folder

    im, stored_size = load_image(args.image, dataset=args.dataset)
    voxel_size = args.voxel_size or stored_size
    out = _out_folder(args)
    progress = not args.quiet and sys.stderr.isatty()
    with report_folder(out) as folder:
        analysis = analyze_image(im, voxel_size=voxel_size, progress=progress)
        summary = {
            "fractalpore_version": __version__,
            "command": "analyze",
            "parameters": {"image": str(args.image), "voxel_size": voxel_size, "dataset": args.dataset},
            "units": {"lengths": "m" if voxel_size else "voxels", "suction": "Pa", "times": "s"},
            "analysis": analysis.to_dict(),
        }
        _write_report(folder, summary, analysis, im, title=f"fractalpore analyze: {args.image.name}", extra_rows=[])
    print(f"fractalpore analyze: {'x'.join(map(str, im.shape))} image, porosity {analysis.porosity:.4f}; report in {out}/report.html")
    return 0


def _paper_laws(D: float, friction: float, porosity: float, analysis) -> list[tuple[str, str, str]]:
    """The study's laws with printed coefficients, for the same D, friction and porosity."""
    from .theory import phi1_from_friction

    d_bc_paper = 2.729 + 0.3049 * D * porosity**2
    return [
        ("Eq. 31: monodisperse porosity at this friction", f"{phi1_from_friction(friction):.4f}",
         "the study's fit; the fractal bed should be denser"),
        ("Eq. 34: D_bc = 2.729 + 0.3049 D phi^2", f"{d_bc_paper:.4f}",
         f"measured {analysis.box_counting.dimension:.4f} (our sizes, voxel scale)"),
    ]


def _write_report(folder: Path, summary: dict, analysis, im: np.ndarray, title: str, extra_rows: list) -> None:
    from .report import write_html, write_summary

    write_summary(folder, summary)
    figures = _figures(folder, analysis, im)
    bc, wb = analysis.box_counting, analysis.weibull
    rows = [
        ("image", "x".join(map(str, analysis.shape)), f"voxel size {analysis.voxel_size:.4g}"),
        ("porosity (image)", f"{analysis.porosity:.4f}", ""),
        *extra_rows,
        ("box-counting dimension D_bc", f"{bc.dimension:.4f}", f"R^2 = {bc.r2:.4f}"),
        ("Weibull scale eta", f"{wb.eta / analysis.voxel_size:.3f}", "voxels (Eq. 44)"),
        ("Weibull shape lambda", f"{wb.lam:.3f}", f"R^2 = {wb.r2:.5f}"),
    ]
    for size, value in zip(analysis.lacunarity.sizes, analysis.lacunarity.values):
        rows.append((f"lacunarity, box {int(size)}", f"{value:.4f}", "Eq. 35-36"))
    for size, value in zip(analysis.succolarity.sizes, analysis.succolarity.values):
        rows.append((f"succolarity z+, box {int(size)}", f"{value:.4f}", "de Melo & Conci"))
    write_html(folder, title, rows, figures, notes=["All numbers, with units and parameters, are in summary.json."])


def _figures(folder: Path, analysis, im: np.ndarray) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plots

    made = []
    units = "voxels" if analysis.implied_swcc is None else "m"
    specs = [
        ("pore_slice.png", "Pore image, middle z slice (white = pore)", lambda ax: plots.image_slice(im, ax=ax)),
        ("pore_size_slice.png", "Pore size map, middle z slice (radius in voxels)", lambda ax: plots.pore_size_map_slice(analysis.pore_size_map, ax=ax)),
        ("box_counting.png", "Box counting with the fitted dimension (Eq. 32)", lambda ax: plots.box_counting_plot(analysis.box_counting, ax=ax)),
        ("lacunarity.png", "Gliding-box lacunarity (Eq. 35-36)", lambda ax: plots.lacunarity_plot(analysis.lacunarity, ax=ax)),
        ("succolarity.png", "Succolarity, direction z+", lambda ax: plots.succolarity_plot(analysis.succolarity, ax=ax)),
        ("pore_size.png", "Cumulative pore size with its Weibull fit (Eq. 44)",
         lambda ax: plots.pore_size_curve_plot(analysis.pore_size_distribution, analysis.weibull, ax=ax, units=units)),
    ]
    if analysis.implied_swcc is not None:
        specs.append(("swcc.png", "Drying SWCC implied by the pore sizes (Young-Laplace, Eq. 47-48)",
                      lambda ax: plots.capillary_swcc_plot(analysis.implied_swcc, ax=ax)))
    for name, caption, draw in specs:
        fig, ax = plt.subplots(figsize=(5, 4), dpi=110)
        draw(ax)
        fig.tight_layout()
        fig.savefig(folder / name)
        plt.close(fig)
        made.append((name, caption))
    return made


if __name__ == "__main__":
    sys.exit(main())

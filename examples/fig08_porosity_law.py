"""Figure 8: fractal packing porosity against Eq. 30 (Liu & Jeng 2019), reproduced with fractalpore.

    python examples/fig08_porosity_law.py            # --quick: tiny packings, 64^3 images, a few minutes
    python examples/fig08_porosity_law.py --medium   # docs/reproduction.md's scale: 1,500-grain bi-dispersed beds, 128^3 images
    python examples/fig08_porosity_law.py --full     # the paper's scale: 512^3 images, the whole (D, mu) grid; hours

Writes the PNG(s) and the data behind them (CSV/JSON) into --out; the DEM and image work is
cached in --out/study_cache.h5, so a second run, or another figure's script pointed at the
same folder, recomputes nothing.  The code is fractalpore.reproduce.fig08_porosity_law.
"""

import argparse

from fractalpore.reproduce import FIGURES


def main(argv=None):
    parser = argparse.ArgumentParser(description=FIGURES["fig08_porosity_law"].title)
    scale = parser.add_mutually_exclusive_group()
    scale.add_argument("--quick", dest="scale", action="store_const", const="quick", help="tiny scale (default)")
    scale.add_argument("--medium", dest="scale", action="store_const", const="medium",
                       help="the scale of docs/reproduction.md (about an hour of DEM for the whole study)")
    scale.add_argument("--full", dest="scale", action="store_const", const="full", help="the paper's scale (hours)")
    parser.set_defaults(scale="quick")
    parser.add_argument("--out", default="out/fig08_porosity_law", help="output folder (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, help="first seed of every case (default: %(default)s)")
    args = parser.parse_args(argv)
    for path in FIGURES["fig08_porosity_law"].make(args.scale, args.out, seed=args.seed, progress=True):
        print(path)


if __name__ == "__main__":
    main()

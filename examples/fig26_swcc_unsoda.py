"""Figure 26: Eq. 49 fitted to UNSODA drying curves (Liu & Jeng 2019), reproduced with fractalpore.

    python examples/fig26_swcc_unsoda.py            # --quick: tiny packings, 64^3 images, a few minutes
    python examples/fig26_swcc_unsoda.py --medium   # docs/reproduction.md's scale: 1,500-grain bi-dispersed beds, 128^3 images
    python examples/fig26_swcc_unsoda.py --full     # the paper's scale: 512^3 images, the whole (D, mu) grid; hours

Writes the PNG(s) and the data behind them (CSV/JSON) into --out; the DEM and image work is
cached in --out/study_cache.h5, so a second run, or another figure's script pointed at the
same folder, recomputes nothing.  The code is fractalpore.reproduce.fig26_swcc_unsoda.
"""

from fractalpore.reproduce import main

if __name__ == "__main__":
    main("fig26_swcc_unsoda")

"""Beyond the paper: how the effect of D on porosity grows with ln A, against Eq. 30 and random close packing.

    python examples/size_ratio_law.py [OUT]
        the quick scale, into the folder OUT (default out/size_ratio_law)
    fractalpore figures size_ratio_law --scale full
        A = 2, 4, 8 and 16 (docs/reproduction.md, "The A sweep")

The study packed one size ratio A = d_max / d_min.  Eq. 30 says that at each D and friction
ln(phi / phi1) is a line through the origin in ln A with the slope beta / (phi1 (1 + (3 - D)^2)).
The figure is ``fractalpore.reproduce.BEYOND_PAPER["size_ratio_law"]``; the lines after it are
the public API calls behind it, to copy: they read the same cache.
"""

import sys
from pathlib import Path

from fractalpore import reproduce, study, theory
from fractalpore.grains import FractalGradation

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/size_ratio_law")
for path in reproduce.BEYOND_PAPER["size_ratio_law"].make("quick", out):
    print(path)

# the A sweep's fractal packings, and the random close packing of each gradation (no fit)
scale = reproduce.SCALES["quick"]
table = study.sweep(
    study.fractal_case, reproduce.size_ratio_cases(scale, seed=0), out / "study_cache.h5", progress=False
)
for i in range(len(table)):
    A, D, mu = table["A"][i], table["D"][i], table["mu"][i]
    rcp = 1.0 - theory.random_close_packing(FractalGradation(D, 1.0, A))
    print(f"# A = {A:g}, D = {D:g}, mu = {mu:g}: porosity {table['porosity'][i]:.4f}, random close packing {rcp:.4f}")

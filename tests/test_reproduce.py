"""The figure registry and the pure pieces behind Figures 5, 6 and 8."""

import inspect
import json
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fractalpore import reproduce, theory
from fractalpore.reproduce import FIGURES, SCALES

PAPER_ORDER = [
    "fig01b_bidispersed_porosity", "fig05_mono_porosity", "fig06_beta", "fig08_porosity_law",
    "fig09_pore_structures", "fig10_box_counting", "fig11_12_box_dimension", "fig13_14_15_lacunarity",
    "fig16_17_succolarity", "fig20_segmentation", "fig21_22_pore_size", "fig23_24_25_weibull", "fig26_swcc_unsoda",
]


def test_figures_lists_every_figure_in_the_paper_order():
    assert list(FIGURES) == PAPER_ORDER


@pytest.mark.parametrize("name", PAPER_ORDER)
def test_each_figure_has_a_title_naming_its_figure_and_the_fixed_make_interface(name):
    fig = FIGURES[name]
    assert fig.name == name
    number = name.split("_")[0][3:].lstrip("0").rstrip("b")
    assert isinstance(fig.title, str) and fig.title.startswith("Figure") and number in fig.title
    params = inspect.signature(fig.make).parameters
    assert list(params)[:4] == ["scale", "out", "seed", "progress"]
    assert params["seed"].default == 0 and params["progress"].default is False


def test_importing_reproduce_does_not_import_matplotlib():
    code = "import sys, fractalpore.reproduce; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_make_refuses_an_unknown_scale_and_a_negative_seed(tmp_path):
    with pytest.raises(ValueError, match="scale"):
        FIGURES["fig05_mono_porosity"].make("huge", tmp_path)
    with pytest.raises(ValueError, match="seed"):
        FIGURES["fig05_mono_porosity"].make("quick", tmp_path, seed=-1)


def test_scales_grow_from_quick_to_full_and_full_is_the_paper_grid():
    q, m, f = SCALES["quick"], SCALES["medium"], SCALES["full"]
    assert q.voxels <= 96 and m.voxels < f.voxels == 512
    assert f.D == (2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9) and f.mu == (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
    assert m.seeds >= 3 and f.seeds >= 3
    for sc in SCALES.values():
        assert sc.beta_d_r[0] == 1.0 and 1.0 in sc.map_d_r and set(sc.mu) <= set(f.mu)


def test_map_cases_compute_the_monodisperse_row_once():
    # at d_r = 1 both sizes are the same grain, so one packing stands for f_p(1, c_r) at every c_r
    cases = reproduce.map_cases(SCALES["medium"], seed=3)
    assert sum(c["d_r"] == 1.0 for c in cases) == 1
    assert len(cases) == 1 + (len(SCALES["medium"].map_d_r) - 1) * len(SCALES["medium"].map_c_r)
    assert {c["seed"] for c in cases} == {3}


def test_beta_is_the_slope_at_unit_size_ratio_of_a_synthetic_bidispersed_porosity():
    # f_p = phi1 + beta (d_r - 1) exactly, repeated seeds with symmetric noise: slope and intercept back
    d_r = np.repeat([1.0, 1.1, 1.2, 1.3], 2)
    noise = np.tile([0.002, -0.002], 4)
    b = reproduce.beta_from_slope(d_r, 0.44 - 0.05 * (d_r - 1.0) + noise)
    assert_allclose([b.beta, b.intercept], [-0.05, 0.44], atol=1e-12)
    assert b.n == 8 and 0 < b.stderr < 0.02 and b.r2 < 1.0
    # a curved f_p: the straight line over d_r <= 1.1 approaches the tangent as the range shrinks
    curved = lambda x: 0.44 - 0.05 * (x - 1) + 0.2 * (x - 1) ** 2  # noqa: E731
    slopes = [reproduce.beta_from_slope(x, curved(x)).beta for x in (np.linspace(1, 1.4, 5), np.linspace(1, 1.1, 5))]
    assert abs(slopes[1] + 0.05) < abs(slopes[0] + 0.05) and abs(slopes[1] + 0.05) < 0.021


def test_beta_from_slope_refuses_bad_input():
    with pytest.raises(ValueError, match="two distinct size ratios"):
        reproduce.beta_from_slope([1.0, 1.0], [0.4, 0.41])
    with pytest.raises(ValueError, match=r"`d_r`.*>= 1"):
        reproduce.beta_from_slope([0.9, 1.1], [0.4, 0.41])
    with pytest.raises(ValueError, match=r"`f_p`.*\(0, 1\)"):
        reproduce.beta_from_slope([1.0, 1.1], [0.4, 1.2])


def test_eq31_refit_recovers_the_paper_coefficients_from_eq31_itself():
    mu = np.array([0.0, 0.1, 0.2, 0.3, 0.5, 0.7])
    f = reproduce.fit_phi1_law(mu, theory.phi1_from_friction(mu))
    assert_allclose(f.predict(mu), theory.phi1_from_friction(mu), atol=1e-7)
    assert f.r2 > 0.999999
    with pytest.raises(ValueError, match="three distinct frictions"):
        reproduce.fit_phi1_law([0.0, 0.5, 0.5, 0.5], [0.38, 0.44, 0.44, 0.44])


def test_eq30_comparison_is_exact_on_eq30_and_flags_the_papers_failure_region():
    D = np.array([2.1, 2.5, 2.7, 2.9, 2.1, 2.5, 2.7, 2.9])
    mu = np.array([0.0] * 4 + [0.5] * 4)
    phi1, beta = {0.0: 0.36, 0.5: 0.44}, {0.0: -0.04, 0.5: -0.06}
    phi = np.array([theory.fractal_porosity(d, 4.0, phi1[m], beta[m]) for d, m in zip(D, mu)])
    exact = reproduce.compare_eq30(D, mu, 4.0, phi, phi1, beta)
    assert_allclose(exact.predicted, phi, rtol=1e-14)
    assert exact.rmse == 0 and exact.r2 == 1
    assert exact.failure_region.tolist() == [False, False, True, True, False, False, False, False]
    # the jammed dense packings stop densifying past D = 2.6: measured above Eq. 30 there only
    jammed = np.where(exact.failure_region, phi + 0.02, phi)
    c = reproduce.compare_eq30(D, mu, 4.0, jammed, phi1, beta)
    assert_allclose([c.bias_failure, c.bias_valid, c.rmse_valid], [0.02, 0.0, 0.0], atol=1e-14)
    assert c.r2 < 1 and c.r2_valid == 1
    with pytest.raises(ValueError, match=r"missing \[0.5\]"):
        reproduce.compare_eq30(D, mu, 4.0, phi, {0.0: 0.36}, beta)


def test_fig26_writes_its_png_and_the_fits_behind_it(tmp_path):
    paths = FIGURES["fig26_swcc_unsoda"].make("quick", tmp_path)
    assert [p.suffix for p in paths] == [".png", ".json"] and all(p.exists() for p in paths)
    assert paths[0].stat().st_size < 200_000
    samples = json.loads(paths[1].read_text())["samples"]
    assert [s["code"] for s in samples] == list(reproduce.UNSODA_CODES)
    assert all(0.95 < s["r2"] <= 1 for s in samples)

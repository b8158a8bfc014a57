"""Cross-check of the van Genuchten and Brooks-Corey fits against unsatfit (Seki's SWCC fitter).

unsatfit is a peer tool, never a dependency: the test skips when it is not installed.
"""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fractalpore import swcc

unsatfit = pytest.importorskip("unsatfit")

# unsatfit bounds theta_s and theta_r only by [0, inf); ours default to theta_r <= min theta and
# theta_s >= max theta, so the comparison frees them to the same [0, 1] box
WIDE = {"theta_r": (0.0, 1.0), "theta_s": (0.0, 1.0)}


def _twelve_samples():
    samples = swcc.unsoda(min_points=10)
    codes = list(samples)[:: len(samples) // 12][:12]  # spread over the whole code range
    return [samples[c] for c in codes]


def _unsatfit(s, model):
    f = unsatfit.Fit()
    f.swrc = (np.asarray(s.psi_cm), np.asarray(s.theta))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # unsatfit's own divide-by-zero at h = 0
        if model == "vg":
            f.set_model("vg", const=["q=1"])
            f.ini = f.get_wrf_vg()[:4]
        else:
            f.set_model("bc", const=[])
            f.ini = f.get_wrf_bc()
        f.optimize()
    assert f.success, f.message
    return f


def test_van_genuchten_matches_unsatfit():
    for s in _twelve_samples():
        theirs = _unsatfit(s, "vg")
        qs, qr, a, m = theirs.fitted
        ours = swcc.fit(s.psi_cm, s.theta, "van_genuchten", bounds=WIDE)
        assert_allclose(ours.r2, theirs.r2_ht, atol=1e-7)
        assert_allclose([ours.params["theta_s"], ours.params["alpha"], ours.params["n"]], [qs, a, 1 / (1 - m)], rtol=1e-4)
        assert_allclose(ours.params["theta_r"], qr, atol=1e-6)


def test_brooks_corey_is_at_least_as_good_as_unsatfit_and_equal_where_both_find_one_minimum():
    improved = 0
    for s in _twelve_samples():
        theirs = _unsatfit(s, "bc")
        ours = swcc.fit(s.psi_cm, s.theta, "brooks_corey", bounds=WIDE)
        assert ours.r2 >= theirs.r2_ht - 1e-9
        if ours.r2 - theirs.r2_ht < 1e-7:
            qs, qr, hb, lam = theirs.fitted
            assert_allclose([ours.params["theta_s"], ours.params["psi_b"], ours.params["lam"]], [qs, hb, lam], rtol=1e-4)
            assert_allclose(ours.params["theta_r"], qr, atol=1e-6)
        else:
            improved += 1  # unsatfit stopped in a local minimum of the kinked BC surface
    assert improved <= 6

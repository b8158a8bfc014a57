"""The SWCC figures: zero suction on a log axis, one curve per fit, one line per model."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fractalpore import swcc

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")


def test_swcc_plot_puts_zero_suction_at_a_zero_tick_and_draws_each_fit():
    import matplotlib.pyplot as plt

    from fractalpore.plots import swcc_plot

    s = swcc.unsoda()[1092]
    fits = [swcc.fit(s.psi_cm, s.theta, m) for m in ("weibull", "kosugi")]
    fig, ax = plt.subplots()
    swcc_plot(s.psi_cm, s.theta, fits, ax=ax)
    points = ax.lines[0]
    assert_allclose(points.get_xdata()[0], 0.1)  # psi = 0 one decade below the first 4 cm point
    assert ax.get_xticklabels()[0].get_text() == "0"
    curves = [line for line in ax.lines[1:] if len(line.get_xdata()) > 1]
    assert len(curves) == 2
    # each fit's theta(0) is drawn at the zero tick
    dashes = [line for line in ax.lines[1:] if len(line.get_xdata()) == 1]
    assert_allclose([d.get_ydata()[0] for d in dashes], [f.params["theta_s"] for f in fits])
    plt.close(fig)


def test_model_comparison_plot_has_one_cumulative_line_per_model():
    import matplotlib.pyplot as plt

    from fractalpore.plots import swcc_model_comparison_plot

    fig, ax = plt.subplots()
    r2 = {"weibull": [0.99, 0.995, 0.9], "kosugi": [0.98, 0.999, 1.0]}
    swcc_model_comparison_plot(r2, ax=ax)
    lines = [line for line in ax.lines if len(line.get_xdata()) == 3]
    assert len(lines) == 2
    assert_allclose(lines[0].get_ydata(), [1 / 3, 2 / 3, 1.0])
    assert_allclose(np.sort(lines[0].get_xdata()), [0.005, 0.01, 0.1], rtol=1e-12)
    plt.close(fig)

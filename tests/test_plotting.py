"""Plots: labelled axes with units, log axes bounded by the data, deterministic SVG."""

import numpy as np
import pytest

import symride
from symride.plotting import figure_svg


@pytest.fixture(scope="module")
def cab_response():
    num = symride.load("cab5").numeric("optimal")
    return num.response(np.geomspace(0.2, 10, 60), ["z2", "phi2", "operator_y"])


def test_every_panel_has_frequency_labels_and_units(cab_response):
    fig = cab_response.plot([("z2", "z0"), ("phi2", "phi0"), ("operator_y", "phi0"), ("operator_y", "y0")])
    visible = [a for a in fig.axes if a.get_visible()]
    assert len(visible) == 3
    for ax in visible:
        assert ax.get_xlabel() == "frequency (Hz)"
        assert any(t.get_text() for t in ax.get_xticklabels()), "a panel lost its x tick labels"
        assert ax.get_title().startswith("input ")
    labels = {a.get_title(): a.get_ylabel() for a in visible}
    assert labels["input z0"] == "transmissibility |H| (-)"
    assert labels["input phi0"] == "|H| (-, m/rad)"           # rad/rad and m/rad on one panel
    assert cab_response.ratio_unit("operator_y", "phi0") == "m/rad"


def test_psd_log_axis_is_bounded_by_the_data():
    psd = symride.get_excitation("iso_tractor_class2")      # zero far from its 2.65 Hz peak
    ax = psd.plot().axes[0]
    low, high = ax.get_ylim()
    assert high / low < 1e9 and low > 0
    assert "(m/s^2)^2/Hz" in ax.get_ylabel()


def test_svg_is_deterministic(cab_response):
    first = figure_svg(cab_response.plot([("z2", "z0")]))
    second = figure_svg(cab_response.plot([("z2", "z0")]))
    assert first == second and first.startswith("<svg")

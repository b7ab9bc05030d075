"""Plots: labelled axes with units, log axes bounded by the data, deterministic SVG."""

import io
import os
import subprocess
import sys
import xml.dom.minidom
from pathlib import Path

import numpy as np
import pytest

import symride
from symride.plotting import as_typed, figure_svg, matplotlib_config_dir, plot_overlay, plot_psd_comparison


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
    assert labels["input phi0"] == "|H| (-, m/rad)"  # rad/rad and m/rad on one panel
    assert cab_response.ratio_unit("operator_y", "phi0") == "m/rad"


def test_psd_log_axis_is_bounded_by_the_data():
    psd = symride.get_excitation("iso_tractor_class2")  # zero far from its 2.65 Hz peak
    ax = psd.plot().axes[0]
    low, high = ax.get_ylim()
    assert high / low < 1e9 and low > 0
    assert "(m/s^2)^2/Hz" in ax.get_ylabel()


def test_svg_is_deterministic(cab_response):
    first = figure_svg(cab_response.plot([("z2", "z0")]))
    second = figure_svg(cab_response.plot([("z2", "z0")]))
    assert first == second and first.startswith("<svg")


# ---------------------------------------------------------------- issue 22: names drawn as typed


#: names from files and users that matplotlib's math text would garble or choke on
HOSTILE_NAMES = {
    "mathtext": "floor $x^2_{1}$",
    "bad-command": r"d$\bad{x}^^$",
    "lone-dollar": "cost in $ per run",
    "backslash": r"C:\runs\new",
    "underscore-caret-brace": "a_b^c{d}",
    "markup": "<script>alert(1)</script> & -->",
}


@pytest.mark.parametrize("name", HOSTILE_NAMES.values(), ids=list(HOSTILE_NAMES))
def test_names_are_drawn_as_typed_in_report_svg(name):
    f = np.geomspace(0.5, 5.0, 10)
    fig = plot_overlay(
        {f"panel {name}": {"ylabel": f"PSD of {name} (m/s^2)", "curves": {name: (f, f)}}}, f"title {name}"
    )
    svg = figure_svg(fig)
    xml.dom.minidom.parseString(svg)  # well-formed: markup in a name is escaped
    texts = [
        t.firstChild.data
        for t in xml.dom.minidom.parseString(svg).getElementsByTagName("text")
        if t.firstChild is not None
    ]
    assert f"title {name}" in texts and name in texts and f"panel {name}" in texts
    assert "<script>" not in svg


@pytest.mark.parametrize("name", HOSTILE_NAMES.values(), ids=list(HOSTILE_NAMES))
def test_a_plot_a_user_saves_themselves_takes_names_as_typed(name):
    """Library use without figure_svg: the plot functions create their texts with math text off."""
    f = np.geomspace(0.5, 5.0, 10)
    fig = plot_psd_comparison({name: (f, f)}, name)
    assert all(not t.get_parse_math() for t in [fig.axes[0].title, *fig.axes[0].get_legend().get_texts()])
    fig.savefig(io.BytesIO(), format="png")  # no mathtext ParseFatalException


def test_a_caller_added_title_is_taken_as_typed_in_svg(cab_response):
    fig = cab_response.plot([("z2", "z0")])
    fig.suptitle(r"mine $\bad$")  # added after the plot function, as the report does
    assert r"mine $\bad$" in figure_svg(fig)


@pytest.mark.parametrize(
    "where", ["tick-labels", "axis-label", "annotation"], ids=["tick-labels", "axis-label", "annotation"]
)
def test_texts_a_caller_adds_anywhere_are_taken_as_typed_in_svg(cab_response, where):
    # the walk skips the ticks an axis has not made yet, not the texts a caller put on an axis
    fig = cab_response.plot([("z2", "z0")])
    ax = fig.axes[0]
    if where == "tick-labels":
        ax.set_yticks([0.5, 1.0], labels=[r"lo $\bad$", r"hi $x^2$"])
    elif where == "axis-label":
        ax.set_ylabel(r"gain $\bad{x}$")
    else:
        ax.annotate(r"peak $\bad$", (1.0, 1.0))
    svg = figure_svg(fig)
    texts = [t.firstChild.data for t in xml.dom.minidom.parseString(svg).getElementsByTagName("text") if t.firstChild]
    want = {
        "tick-labels": [r"lo $\bad$", r"hi $x^2$"],
        "axis-label": [r"gain $\bad{x}$"],
        "annotation": [r"peak $\bad$"],
    }
    assert set(want[where]) <= set(texts)


def test_taking_a_figure_as_typed_makes_no_ticks(cab_response):
    fig = cab_response.plot([("z2", "z0")])
    axes = [a for ax in fig.axes for a in (ax.xaxis, ax.yaxis)]
    before = [len(vars(a).get("minorTicks", ())) for a in axes]
    as_typed(fig)
    assert [len(vars(a).get("minorTicks", ())) for a in axes] == before


# ---------------------------------------------------------------- issue 22: no matplotlib warning on stderr


@pytest.fixture()
def not_a_folder(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    return blocker


@pytest.mark.parametrize(
    "case", ["mplconfigdir-set", "default-usable", "home-unusable", "home-and-cache-unusable", "xdg-config-unusable"]
)
def test_matplotlib_gets_a_usable_config_folder(tmp_path, not_a_folder, monkeypatch, case):
    """With an unusable home matplotlib warned on stderr on every run ('mkdir -p failed ... Matplotlib created a
    temporary cache directory'); symride names it a folder first."""
    good, bad = tmp_path / "home", not_a_folder / "home"
    env = {
        "mplconfigdir-set": {"MPLCONFIGDIR": str(bad), "HOME": str(bad)},
        "default-usable": {"HOME": str(good), "XDG_CACHE_HOME": str(good / ".cache")},
        "home-unusable": {"HOME": str(bad), "XDG_CACHE_HOME": str(good / "cache")},
        "home-and-cache-unusable": {"HOME": str(bad), "XDG_CACHE_HOME": str(bad / "cache")},
        "xdg-config-unusable": {"HOME": str(good), "XDG_CONFIG_HOME": str(bad), "XDG_CACHE_HOME": str(good / "c")},
    }[case]
    monkeypatch.setenv("XDG_CACHE_HOME", env.get("XDG_CACHE_HOME", str(good / ".cache")))  # platformdirs reads it
    folder = matplotlib_config_dir(env, home=Path(env["HOME"]), platform="linux")
    if case in ("mplconfigdir-set", "default-usable"):
        assert folder is None
    elif case in ("home-unusable", "xdg-config-unusable"):
        assert folder == str(Path(env["XDG_CACHE_HOME"]) / "symride" / "matplotlib")
    else:
        assert Path(folder).is_dir() and Path(folder).name.startswith("symride-matplotlib-")


@pytest.mark.slow
def test_a_report_figure_with_an_unusable_home_writes_nothing_to_stderr(tmp_path, not_a_folder):
    env = {k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME")}
    env |= {"HOME": str(not_a_folder / "home"), "XDG_CACHE_HOME": str(not_a_folder / "cache")}
    code = (
        "import numpy as np; from symride.plotting import plot_overlay, figure_svg; "
        "f = np.geomspace(1, 10, 5); print(len(figure_svg(plot_overlay({'p': {'ylabel': 'y (m)', "
        "'curves': {'a': (f, f)}}}, 't'))) > 0)"
    )
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "True"
    assert proc.stderr == ""

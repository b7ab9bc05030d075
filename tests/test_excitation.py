"""Excitations: the PSD object, the library's spectra against their sources, data files."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from symride.criteria import iso2631_1985 as iso85
from symride.excitation.datafile import parse_psd_text, read_psd_file, write_psd_file
from symride.excitation.library import EXCITATIONS, ROAD_GD_N0, get_excitation
from symride.excitation.spectrum import PSD, ExcitationError

SEAT_TESTS = [n for n, s in EXCITATIONS.items() if n.startswith(("em", "ag"))]


@pytest.mark.parametrize("name", SEAT_TESTS)
def test_seat_test_spectra_reproduce_their_stated_rms(name):
    computed, stated = EXCITATIONS[name].check()
    tol = 0.05 if EXCITATIONS[name].uncertain else 0.005  # EM7: stated 2.36, integrates to 2.255
    assert computed == pytest.approx(stated, rel=tol)


def test_em7_discrepancy_is_the_documented_one():
    computed, stated = EXCITATIONS["em7"].check()
    assert computed == pytest.approx(2.255, abs=0.002) and stated == 2.36


@pytest.mark.parametrize(
    "name, peak_hz, peak, band",
    [("iso_tractor_class1", 3.25, 6.0, 0.33), ("iso_tractor_class2", 2.65, 5.5, 0.30)],
    ids=["class1", "class2"],
)
def test_iso_tractor_classes(name, peak_hz, peak, band):
    p = get_excitation(name, np.linspace(0.5, 8, 3001))
    i = int(np.argmax(p.auto["z"]))
    assert p.freqs_hz[i] == pytest.approx(peak_hz, abs=0.003) and p.auto["z"][i] == pytest.approx(peak, rel=1e-4)
    assert p.mean_square("z") == pytest.approx(peak * band * math.sqrt(2 * math.pi), rel=1e-4)


@pytest.mark.parametrize("letter", list("ABCDEFGH"))
def test_iso8608_road_classes(letter):
    v = 10.0
    f = np.array([0.5, 1.0, 2.0])
    p = get_excitation(f"iso8608_{letter.lower()}", f, speed=v)
    gd = ROAD_GD_N0[letter] * ((f / v) / 0.1) ** -2
    assert_allclose(p.auto["z"], (2 * np.pi * f) ** 4 * gd / v, rtol=1e-12)
    assert ROAD_GD_N0[letter] == pytest.approx(2.0 ** (2 * "ABCDEFGH".index(letter) + 4) * 1e-6)


def test_road_spatial_range_limits_the_temporal_band():
    p = get_excitation("iso8608_c", np.array([0.01, 0.2, 30.0]), speed=2.0)
    assert p.auto["z"][0] == 0 and p.auto["z"][1] > 0 and p.auto["z"][2] == 0


def test_silsoe_approx_follows_the_thesis_statements():
    p = get_excitation("silsoe_approx")
    f = p.freqs_hz
    peak = {a: f[np.argmax(p.auto[a])] for a in p.axes}
    assert peak["z"] == pytest.approx(2.6, abs=0.05)
    assert 1.5 <= peak["x"] <= 3.5 and 1.5 <= peak["theta"] <= 3.5
    assert peak["y"] == pytest.approx(1.1, abs=0.05) and peak["phi"] == pytest.approx(1.0, abs=0.05)
    roll = p.auto["phi"]
    assert roll[np.argmin(abs(f - 3.0))] > 10 * roll[np.argmin(abs(f - 2.2))]  # second roll peak at 3 Hz
    assert p.mean_square("z", 3.5, 20) < 0.02 * p.mean_square("z")  # bounce only up to ~3 Hz
    assert p.at([1.0]).auto["y"][0] > 0.85**2 / 0.23  # lateral above 3.1 at 1 Hz
    for axis, crit in (("z", "vertical"), ("x", "horizontal"), ("y", "horizontal")):
        centres, band = iso85.band_rms(f, p.auto[axis])
        exposure = iso85.allowable_exposure(centres, band, crit)
        assert exposure.status == "within" and exposure.hours < 1.0, axis  # above the 1 h boundary
    assert "APPROXIMATION" in p.description and "not digitised" in p.provenance


def test_loglog_interpolation_is_exact_for_power_laws():
    f = np.geomspace(0.5, 20, 9)
    p = PSD(f, {"z": 3.0 * f**-2.5}, {"z": "(m/s^2)^2/Hz"})
    g = np.geomspace(0.6, 19, 50)
    assert_allclose(p.at(g).auto["z"], 3.0 * g**-2.5, rtol=1e-12)


def test_outside_the_data_range():
    p = PSD([1.0, 2.0], {"z": [1.0, 1.0]}, {"z": "(m/s^2)^2/Hz"})
    assert p.at([0.5, 1.5, 3.0]).auto["z"].tolist() == [0.0, 1.0, 0.0]
    assert p.at([0.5, 3.0], outside="hold").auto["z"].tolist() == [1.0, 1.0]
    with pytest.raises(ExcitationError, match="outside its range"):
        p.at([3.0], outside="error")


def test_units_are_converted_to_si():
    p = PSD([1.0, 2.0], {"z": [1.0, 2.0]}, {"z": "g^2/Hz"})
    assert_allclose(p.auto["z"], np.array([1.0, 2.0]) * 9.80665**2)
    assert p.units["z"] == "(m/s^2)^2/Hz"


def test_input_matrix_maps_axes_to_inputs_with_cross_spectra():
    f = np.array([1.0, 2.0])
    p = PSD(
        f,
        {"z": [4.0, 4.0], "theta": [1.0, 1.0]},
        {"z": "(m/s^2)^2/Hz", "theta": "(rad/s^2)^2/Hz"},
        cross={("z", "theta"): [1.0 + 1.0j, 0.5]},
    )
    S = p.input_matrix(["z0", "theta0", "phi0"])
    assert S.shape == (2, 3, 3)
    assert S[0, 0, 1] == 1 + 1j and S[0, 1, 0] == 1 - 1j and S[0, 2, 2] == 0
    assert_allclose(S, np.conj(np.swapaxes(S, 1, 2)))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"freqs_hz": [1.0, 1.0], "auto": {"z": [1, 1]}}, "increase strictly"),
        ({"freqs_hz": [-1.0, 1.0], "auto": {"z": [1, 1]}}, ">= 0"),
        ({"freqs_hz": [1.0, 2.0], "auto": {"z": [1, -1]}}, "negative PSD"),
        ({"freqs_hz": [1.0, 2.0], "auto": {"z": [1, np.nan]}}, "NaN"),
        ({"freqs_hz": [1.0, 2.0], "auto": {"z": [1, 1, 1]}}, "3 values for 2"),
        ({"freqs_hz": [1.0, 2.0], "auto": {"z": [1, 1]}, "units": {"z": "furlongs"}}, "unknown unit 'furlongs'"),
        (
            {"freqs_hz": [1.0, 2.0], "auto": {"z": [1, 1], "y": [1, 1]}, "cross": {("z", "y"): [2.0, 0.0]}},
            "coherence above 1",
        ),
    ],
    ids=["non-increasing", "negative-f", "negative", "nan", "shape", "unit", "coherence"],
)
def test_bad_psd(kwargs, message):
    units = kwargs.pop("units", {a: "(m/s^2)^2/Hz" for a in kwargs["auto"]})
    with pytest.raises(ExcitationError, match=message):
        PSD(kwargs["freqs_hz"], kwargs["auto"], units, kwargs.get("cross", {}))


def test_data_file_round_trip_with_cross_spectra(tmp_path):
    f = np.geomspace(0.5, 10, 30)
    p = PSD(
        f,
        {"z": f**-1, "x": 0.5 * f**-1},
        {"z": "(m/s^2)^2/Hz", "x": "(m/s^2)^2/Hz"},
        cross={("z", "x"): 0.3 * f**-1 * np.exp(0.4j)},
        name="test",
        description="d",
        provenance="p",
    )
    path = write_psd_file(p, tmp_path / "t.psd")
    q = read_psd_file(path)
    assert q.name == "test" and q.axes == ["z", "x"] and q.provenance == "p"
    assert_allclose(q.auto["z"], p.auto["z"], rtol=1e-8)
    assert_allclose(q.cross[("z", "x")], p.cross[("z", "x")], rtol=1e-8)


GOOD = "# name: t\n# units: Hz, (m/s^2)^2/Hz, (m/s^2)^2/Hz\nf, z, x\n0.5, 1, 2\n1.0, 1, 2\n2.0, 1, 2\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (GOOD.replace("1.0, 1, 2", "1.0, 1"), r":5: 2 values for 3 columns \(missing column\)"),
        (GOOD.replace("2.0, 1, 2", "0.9, 1, 2"), r":6: frequencies must increase strictly: 0.9 after 1"),
        (GOOD.replace("1.0, 1, 2", "1.0, -1, 2"), r":5: column z: negative PSD value -1"),
        (GOOD.replace("1.0, 1, 2", "1.0, nan, 2"), r":5: column z: nan is not finite"),
        (GOOD.replace("1.0, 1, 2", "1.0, one, 2"), r":5: column z: not a number: 'one'"),
        (GOOD.replace("(m/s^2)^2/Hz, (m/s^2)^2/Hz", "(m/s^2)^2/Hz, (ft/s^2)^2/Hz"), r":2: column x: unknown unit"),
        (GOOD.replace("# units: Hz, (m/s^2)^2/Hz, (m/s^2)^2/Hz\n", ""), "missing '# units:' header"),
        (GOOD.replace("f, z, x", "freq, z, x"), "first column must be 'f'"),
        (GOOD.replace("f, z, x", "f, z, Re(z,x)"), "needs its Im"),
        (GOOD.replace("\n0.5, 1, 2\n1.0, 1, 2\n2.0, 1, 2\n", "\n0.5, 1, 2\n"), "at least 2 data rows"),
    ],
    ids=[
        "missing-column",
        "non-increasing",
        "negative",
        "nan",
        "not-a-number",
        "unknown-unit",
        "no-units",
        "first-column",
        "cross-without-imag",
        "one-row",
    ],
)
def test_malformed_data_files(text, message):
    with pytest.raises(ExcitationError, match=message):
        parse_psd_text(text, "t.psd")


def test_data_file_problems_are_all_reported():
    text = GOOD.replace("1.0, 1, 2", "1.0, -1, nan").replace("2.0, 1, 2", "0.7, 1, 2")
    with pytest.raises(ExcitationError) as info:
        parse_psd_text(text, "t.psd")
    assert len(info.value.problems) == 3


def test_unknown_excitation_lists_the_valid_ones():
    with pytest.raises(ExcitationError, match="valid: iso_tractor_class1, iso_tractor_class2, em1"):
        get_excitation("class3")
    with pytest.raises(TypeError, match="takes options"):
        get_excitation("iso_tractor_class2", speed=3.0)


# ---------------------------------------------- issue 22: PSD files hold bounded, finite values
HEADER = "# units: Hz, (m/s^2)^2/Hz\nf, z\n"
HOSTILE_ROWS = [
    ("1, 1e308\n2, 1\n", r"x.psd:3: column z: 1e308 is above the largest accepted PSD value 1e\+12"),
    ("1, 1.7976931348623157e308\n2, 1\n", r"x.psd:3: column z: .* is above the largest accepted"),
    ("1, 1e-310\n2, 1\n", r"x.psd:3: column z: 1e-310 is below the smallest accepted nonzero PSD value 1e-30"),
    ("1, 5e-324\n2, 1\n", r"x.psd:3: column z: 5e-324 is below the smallest"),
    ("1, -1\n2, 1\n", r"x.psd:3: column z: negative PSD value -1"),
    ("1, nan\n2, 1\n", r"x.psd:3: column z: nan is not finite"),
    ("1, inf\n2, 1\n", r"x.psd:3: column z: inf is not finite"),
    ("2, 1\n1, 1\n", r"x.psd:4: frequencies must increase strictly: 1 after 2"),
    ("1, 1\n1, 1\n", r"x.psd:4: frequencies must increase strictly: 1 after 1"),
    ("1, 1\n", r"x.psd: need at least 2 data rows, got 1"),
    ("-1, 1\n0, 1\n", r"x.psd:3: column f: negative frequency -1"),
    ("1, 1\n1e9, 1\n", r"x.psd:4: column f: frequency 1e9 Hz is above 100000 Hz"),
    ("1, 1\n1e308, 1\n", r"x.psd:4: column f: frequency 1e308 Hz is above"),
]


@pytest.mark.parametrize(
    ("rows", "message"),
    HOSTILE_ROWS,
    ids=[
        "1e308",
        "float-max",
        "denormal",
        "smallest-denormal",
        "negative",
        "nan",
        "inf",
        "decreasing",
        "duplicate",
        "single-row",
        "negative-f",
        "f-1e9",
        "f-1e308",
    ],
)
def test_psd_file_values_out_of_range_name_file_line_and_range(rows, message):
    with pytest.raises(ExcitationError, match=message):
        parse_psd_text(HEADER + rows, "x.psd")


def test_the_bound_applies_in_the_file_unit():
    """1e10 g^2/Hz is 9.6e11 in SI (accepted); 2e10 g^2/Hz is 1.9e12 (refused, the limit given in g^2/Hz)."""
    ok = parse_psd_text("# units: Hz, g^2/Hz\nf, z\n1, 1e10\n2, 1\n", "x.psd")
    assert ok.auto["z"][0] == pytest.approx(1e10 * 9.80665**2)
    with pytest.raises(ExcitationError, match=r"2e10 is above the largest accepted PSD value 1.03\d+e\+10 g\^2/Hz"):
        parse_psd_text("# units: Hz, g^2/Hz\nf, z\n1, 2e10\n2, 1\n", "x.psd")


def test_small_cross_spectrum_parts_are_data_not_errors():
    text = "# units: Hz, (m/s^2)^2/Hz, (m/s^2)^2/Hz, -, -\nf, z, x, Re(z,x), Im(z,x)\n1, 1, 1, 0.5, 1e-40\n2, 1, 1, 0.5, 0\n"
    assert parse_psd_text(text, "x.psd").cross[("z", "x")][0].imag == pytest.approx(1e-40)


@pytest.mark.parametrize(
    ("auto", "message"),
    [({"z": [1e308, 1.0]}, "above the largest accepted"), ({"z": [1e13, 1.0]}, "above the largest accepted")],
    ids=["1e308", "1e13"],
)
def test_a_psd_built_in_code_is_bounded_too(auto, message):
    with pytest.raises(ExcitationError, match=message):
        PSD([1.0, 2.0], auto, {"z": "(m/s^2)^2/Hz"})


@pytest.mark.slow
def test_a_ride_on_a_file_of_extreme_values_is_a_clear_error_not_inf(tmp_path):
    """The issue's case: exit 2 with the file and line, never an rms of inf with exit 0."""
    import subprocess
    import sys

    p = tmp_path / "huge.psd"
    p.write_text(HEADER + "0.5, 1e308\n20, 1e308\n")
    proc = subprocess.run(
        [sys.executable, "-m", "symride", "ride", "seat_bounce", "--excitation", str(p)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2 and "huge.psd:3: column z: 1e308 is above the largest accepted" in proc.stderr
    assert "inf" not in proc.stdout


# ------------------------------------- issue 22: text written into a PSD file's header stays on its line
@pytest.mark.parametrize(
    "text",
    ["floor\n3.0, 1e9", "floor\r\n# units: Hz, g^2/Hz", "a\rb", "a\u2028b\u2029c", "a\x0bb\x0cc\x85d", "a\x00\x1bb"],
    ids=["newline-row", "crlf-units", "cr", "unicode-separators", "vt-ff-nel", "nul-esc"],
)
def test_psd_file_header_text_cannot_add_lines(tmp_path, text):
    f = np.array([0.5, 1.0, 2.0])
    p = PSD(f, {"z": np.ones(3)}, {"z": "(m/s^2)^2/Hz"}, name=text, description=text, provenance=text)
    path = write_psd_file(p, tmp_path / "t.psd")
    raw = path.read_text(encoding="utf-8")
    assert len(raw.splitlines()) == 4 + 2 + 3  # marker, name, description, provenance; units, columns; rows
    q = read_psd_file(path)
    assert_allclose(q.freqs_hz, f)
    assert_allclose(q.auto["z"], np.ones(3))
    assert q.name.isprintable()
    assert "".join(q.name.split()) == "".join(c for c in text if c.isprintable() and not c.isspace())

"""Model composition: sub-models in namespaces, inputs connected to motions of other sub-models."""

import json
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import symride
from symride.errors import ModelError, ModelFileError
from symride.modelfile.files import bundled_dir
from symride.modelfile.loader import parse_model_text
from symride.symbolic import compose_models, namespace_model, resolve_connections

COMPOSED = symride.load("cab5_bounce_seat")
HAND = symride.load("cab_seat_bounce")


def _plain(expr):
    """Namespaced symbols renamed to the hand-written model's (``cab.z2`` -> ``z2``, ``seat.h`` -> ``h1``)."""
    mapping = {s: sp.Symbol(s.name.split(".")[-1], real=True) for s in expr.free_symbols}
    mapping[sp.Symbol("seat.h", real=True)] = sp.Symbol("h1", real=True)
    return expr.xreplace(mapping)


@pytest.mark.parametrize("matrix", ["M", "C", "K", "Cf", "Kf"])
def test_composed_cab_and_seat_equal_the_hand_written_model(matrix):
    composed = getattr(COMPOSED.symbolic, matrix)
    hand = getattr(HAND.symbolic, matrix)
    assert composed.shape == hand.shape
    assert sp.expand(_plain(composed) - hand) == sp.zeros(*hand.shape)


@pytest.mark.parametrize("names", [("seat.z1", "z1"), ("seat.operator_x", "operator_x"),
                                   ("seat.operator_y", "operator_y"), ("cab.operator_z", "seat_floor_z"),
                                   ("seat.seat", "seat")], ids=lambda n: n[0] if isinstance(n, tuple) else n)
def test_composed_outputs_equal_the_hand_written_ones(names):
    a, b = COMPOSED.symbolic.output_rows(names[0])
    ha, hb = HAND.symbolic.output_rows(names[1])
    assert sp.expand(_plain(a) - ha) == sp.zeros(*ha.shape)
    assert sp.expand(_plain(b) - hb) == sp.zeros(*hb.shape)


def test_composed_derived_parameter_ties_the_seat_height_to_the_cab():
    p = COMPOSED.symbolic.parameter("seat.h")
    assert p.derived and p.expr == sp.Symbol("cab.h1", real=True)
    assert "seat.h" not in COMPOSED.values("optimal")


@pytest.mark.parametrize("set_name", ["optimal", "nominal"])
def test_composed_model_numbers_equal_the_hand_written_one(set_name):
    composed = COMPOSED.numeric(set_name).modes()
    hand = HAND.numeric(set_name).modes()
    assert_allclose(composed.frequencies_hz, hand.frequencies_hz, rtol=1e-12)
    assert_allclose(composed.damping_ratios, hand.damping_ratios, rtol=1e-10)
    f = np.linspace(0.2, 10.0, 50)
    Tc = COMPOSED.numeric(set_name).transmissibility(f, "seat.z1", "z0")
    Th = HAND.numeric(set_name).transmissibility(f, "z1", "z0")
    assert_allclose(Tc, Th, rtol=1e-10)


def test_composed_sets_come_from_the_sub_models_sets():
    values = COMPOSED.values("nominal")
    assert values["seat.K7"] == 7000.0 and values["cab.K1"] == 10000.0
    assert values["seat.M0"] == 85.0
    assert COMPOSED.parameter_sets["optimal"].assumed["seat.Iths"]


def test_nonlinear_laws_are_kept_and_namespaced():
    b = symride.ModelBuilder("two_bounce_seats")
    b.submodel("low", symride.load("seat_bounce").spec)
    b.submodel("up", symride.load("seat_bounce").spec)
    b.connect("up.z0", "low.z1")
    model = symride.Model(b.build())
    names = [(link.name, law.kind) for link, law in model.symbolic.nonlinear_elements]
    assert names == [(f"{p}.suspension", k) for p in ("low", "up") for k in ("coulomb", "orifice", "stop")]
    # the upper seat's suspension now deflects against the lower seat's operator
    up = next(l for l in model.symbolic.links if l.name == "up.suspension")
    assert up.deflection == sp.Symbol("up.zs", real=True) - sp.Symbol("low.z1", real=True)
    assert model.numeric("optimal").modes().frequencies_hz.size == 4


def test_prescribed_motion_of_a_part_adds_no_equation_on_its_own():
    part = symride.load("bounce_seat_rigid_operator").symbolic
    assert part.M == sp.Matrix([[sp.Symbol("M0", real=True)]])
    assert part.Kf[0, :].tolist()[0][1:] == [0, 0, 0, 0]


def test_namespaced_symbols_print_with_the_prefix_as_superscript():
    latex = COMPOSED.latex()
    # the prefix is a name of several letters: upright, one identifier
    assert r"z^{\mathrm{cab}}_{2}" in latex and r"z^{\mathrm{seat}}_{1}" in latex and r"K^{\mathrm{seat}}_{7}" in latex


def test_nested_composition():
    text = '''
name = "vehicle_with_cab"
[[inputs]]
name = "z0"
[[submodels]]
name = "cabin"
model = "cab5_bounce_seat"
[[connections]]
inputs = ["cabin.z0"]
to = ["z0"]
'''
    spec = parse_model_text(text)
    names = [c.name for c in spec.symbolic.coordinates]
    assert names[-1] == "cabin.seat.z1" and len(names) == 6
    assert [c.name for c in spec.symbolic.inputs] == ["z0", "cabin.theta0", "cabin.phi0", "cabin.y0", "cabin.x0"]


def test_resolve_connections_follows_chains_and_refuses_cycles():
    a, b, c = sp.symbols("a b c")
    assert resolve_connections({a: b + c, b: 2 * c}) == {a: 3 * c, b: 2 * c}
    with pytest.raises(ModelError, match="cycle"):
        resolve_connections({a: b, b: a})


def test_compose_models_python_api_matches_the_file():
    cab = namespace_model(symride.load("cab5").symbolic, "cab")
    seat = namespace_model(symride.load("bounce_seat_rigid_operator").symbolic, "seat")
    sym = {**cab.symbols, **seat.symbols}
    connections = {sym["seat.z0"]: sym["cab.operator_z"], sym["seat.theta0"]: sym["cab.theta2"],
                   sym["seat.phi0"]: sym["cab.phi2"], sym["seat.x0"]: sym["cab.x2"], sym["seat.y0"]: sym["cab.y2"]}
    model = compose_models("api", [cab, seat], connections)
    mapping = {sp.Symbol(f"cab.{n}", real=True): sp.Symbol(n, real=True) for n in ("z0", "theta0", "phi0", "y0", "x0")}
    assert sp.expand(model.K - COMPOSED.symbolic.K) == sp.zeros(6, 6)
    assert sp.expand(model.Kf - COMPOSED.symbolic.Kf.xreplace({v: k for k, v in mapping.items()})) == sp.zeros(6, 5)


# ----------------------------------------------------------------- bad files
BASE = '''name = "bad"
[[submodels]]
name = "cab"
model = "cab5"
[[submodels]]
name = "seat"
model = "bounce_seat_rigid_operator"
[[connections]]
inputs = ["seat.z0", "seat.theta0", "seat.phi0", "seat.x0", "seat.y0"]
to = ["cab.operator_z", "cab.theta2", "cab.phi2", "cab.x2", "cab.y2"]
'''


@pytest.mark.parametrize("extra, message, marker", [
    ('[[connections]]\ninputs = "seat.z9"\nto = "cab.z2"\n', "unknown input 'seat.z9'", 'inputs = "seat.z9"'),
    ('[[connections]]\ninputs = "seat.z1"\nto = "cab.z2"\n', "a coordinate, not an input", 'inputs = "seat.z1"'),
    ('[[connections]]\ninputs = ["cab.x0", "cab.y0"]\nto = ["seat.z1"]\n', "dimension mismatch: 2 input(s)",
     'inputs = ["cab.x0"'),
    ('[[connections]]\ninputs = "cab.phi0"\nto = "seat.z1"\n', "dimension mismatch", 'to = "seat.z1"'),
    ('[[connections]]\ninputs = "seat.z0"\nto = "cab.z2"\n', "connected twice", 'inputs = "seat.z0"\nto = "cab.z2"'),
    ('[[connections]]\ninputs = "cab.x0"\nto = "seat.z1 + 0.1"\n', "constant term", 'to = "seat.z1 + 0.1"'),
    ('[[connections]]\ninputs = "cab.x0"\nto = "seat.z1*cab.theta2"\n', "not linear", 'to = "seat.z1*'),
    ('[[connections]]\ninputs = "cab.x0"\nto = "cab.h1"\n', "names none", 'to = "cab.h1"'),
    ('[[inputs]]\nname = "w"\n[[connections]]\ninputs = ["cab.z0", "cab.y0"]\nto = ["cab.y0 + w", "cab.z0"]\n',
     "cycle", None),
    ('[[connections]]\ninputs = "cab.x0"\nto = "seat.nope"\n', "unknown name 'seat.nope'", 'to = "seat.nope"'),
    ('[[submodels]]\nname = "extra"\nmodel = "no_such_model"\n', "no bundled model of that name",
     'model = "no_such_model"'),
    ('[[submodels]]\nname = "cab"\nmodel = "cab5"\n', "duplicate sub-model name", None),
    ('[parameters]\nseat.hh = { derived = "cab.h1" }\n', "unknown sub-model parameter 'seat.hh'", "seat.hh"),
    ('[parameters]\nseat.h = "cab.h1"\n', "tied to others", "seat.h"),
    ('[sets.x]\nsubmodels = { cab = "nope" }\n', "has no set 'nope'", "submodels = {"),
    ('[sets.x]\nsubmodels = { cabin = "optimal" }\n', "unknown sub-model 'cabin'", "submodels = {"),
    ('[[connections]]\ninputs = "cab.x0"\nfrom = "seat.z1"\n', "unknown key 'from'", 'from = "seat.z1"'),
], ids=["unknown-input", "coordinate-not-input", "length-mismatch", "quantity-mismatch", "connected-twice",
        "constant-term", "not-linear", "not-a-motion", "cycle", "unknown-output", "unknown-submodel",
        "duplicate-prefix", "unknown-tie", "tie-not-a-table", "unknown-sub-set", "set-unknown-prefix", "unknown-key"])
def test_bad_composition_names_file_line_and_valid_choices(extra, message, marker):
    text = BASE + extra
    with pytest.raises(ModelFileError) as info:
        parse_model_text(text, "<string>")
    text_message = str(info.value)
    assert message in text_message
    if marker is not None:
        line = text[:text.index(marker)].count("\n") + 1
        hits = [p for p in info.value.problems if message in p]
        assert hits and hits[0].startswith(f"<string>:{line}:"), (line, hits)


def test_unknown_input_lists_the_valid_inputs():
    with pytest.raises(ModelFileError) as info:
        parse_model_text(BASE + '[[connections]]\ninputs = "seat.z9"\nto = "cab.z2"\n')
    assert "valid: cab.z0, cab.theta0, cab.phi0, cab.y0, cab.x0, seat.z0, seat.x0" in str(info.value)


def test_connections_need_submodels():
    with pytest.raises(ModelFileError, match="connections need"):
        parse_model_text('name = "x"\n[[connections]]\ninputs = "a.z0"\nto = "z"\n')


def test_a_file_that_includes_itself_is_refused(tmp_path):
    (tmp_path / "loop.toml").write_text('name = "loop"\n[[submodels]]\nname = "again"\nmodel = "loop.toml"\n')
    with pytest.raises(ModelFileError, match="includes itself"):
        symride.load(tmp_path / "loop.toml")


def test_sub_model_paths_stay_inside_the_folder(tmp_path):
    (tmp_path / "out.toml").write_text('name = "out"\n[[submodels]]\nname = "x"\nmodel = "../cab5.toml"\n')
    with pytest.raises(ModelFileError, match="without '..'"):
        symride.load(tmp_path / "out.toml")


def test_digest_follows_the_sub_model_files(tmp_path):
    part = bundled_dir() / "parts" / "bounce_seat_rigid_operator.toml"
    (tmp_path / "seat.toml").write_text(part.read_text())
    (tmp_path / "top.toml").write_text(BASE.replace('"bounce_seat_rigid_operator"', '"seat.toml"'))
    first = symride.load(tmp_path / "top.toml").spec.digest
    (tmp_path / "seat.toml").write_text(part.read_text().replace("K7 = 8000.0", "K7 = 8100.0"))
    symride.clear_cache()
    second = symride.load(tmp_path / "top.toml")
    assert second.spec.digest != first
    assert second.values("optimal")["seat.K7"] == 8100.0


def _cli_json(*args):
    out = subprocess.run([sys.executable, "-m", "symride", *args, "--json"], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


def test_cli_sets_namespaced_parameters():
    composed = _cli_json("modes", "cab5_bounce_seat", "--set", "seat.K7=9000")
    hand = _cli_json("modes", "cab_seat_bounce", "--set", "K7=9000")
    assert_allclose([m["frequency_hz"] for m in composed["modes"]], [m["frequency_hz"] for m in hand["modes"]],
                    rtol=1e-12)
    assert [m["coordinate"] for m in composed["modes"]][-1] == "seat.z1"


def test_cli_lists_parts_and_composed_models():
    listing = _cli_json("models", "--all")["models"]
    kinds = {m["name"]: m["kind"] for m in listing}
    assert kinds["cab5_bounce_seat"] == "composed" and kinds["bounce_seat_rigid_operator"] == "part"
    assert next(m for m in listing if m["name"] == "cab5_bounce_seat")["dof"] == 6
    assert "kind" not in _cli_json("models")["models"][0]


def test_python_built_composition_digest_follows_its_sub_models():
    text = (bundled_dir() / "seat_bounce.toml").read_text()
    specs = [parse_model_text(text), parse_model_text(text.replace("Kz = 7167.0", "Kz = 7200.0"))]
    digests = []
    for spec in specs:
        b = symride.ModelBuilder("pair")
        b.submodel("a", spec)
        digests.append(b.build().digest)
    assert digests[0] != digests[1]

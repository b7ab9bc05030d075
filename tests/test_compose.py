"""Model composition: sub-models in namespaces, inputs connected to motions of other sub-models."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import symride
from conftest import cab_seat_composition_text
from symride.errors import ModelError, ModelFileError
from symride.modelfile.compose import CompositionSize, composition_size
from symride.modelfile.files import bundled_dir
from symride.modelfile.loader import parse_model_text
from symride.symbolic import compose_models, namespace_model, resolve_connections
from symride.symbolic.compose import MAX_COMPOSED_DOF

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


@pytest.mark.parametrize(
    "names",
    [
        ("seat.z1", "z1"),
        ("seat.operator_x", "operator_x"),
        ("seat.operator_y", "operator_y"),
        ("cab.operator_z", "seat_floor_z"),
        ("seat.seat", "seat"),
    ],
    ids=lambda n: n[0] if isinstance(n, tuple) else n,
)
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
    text = """
name = "vehicle_with_cab"
[[inputs]]
name = "z0"
[[submodels]]
name = "cabin"
model = "cab5_bounce_seat"
[[connections]]
inputs = ["cabin.z0"]
to = ["z0"]
"""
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
    connections = {
        sym["seat.z0"]: sym["cab.operator_z"],
        sym["seat.theta0"]: sym["cab.theta2"],
        sym["seat.phi0"]: sym["cab.phi2"],
        sym["seat.x0"]: sym["cab.x2"],
        sym["seat.y0"]: sym["cab.y2"],
    }
    model = compose_models("api", [cab, seat], connections)
    mapping = {sp.Symbol(f"cab.{n}", real=True): sp.Symbol(n, real=True) for n in ("z0", "theta0", "phi0", "y0", "x0")}
    assert sp.expand(model.K - COMPOSED.symbolic.K) == sp.zeros(6, 6)
    assert sp.expand(model.Kf - COMPOSED.symbolic.Kf.xreplace({v: k for k, v in mapping.items()})) == sp.zeros(6, 5)


# ----------------------------------------------------------------- bad files
BASE = cab_seat_composition_text("bad")


@pytest.mark.slow
@pytest.mark.parametrize(
    "extra, message, marker",
    [
        ('[[connections]]\ninputs = "seat.z9"\nto = "cab.z2"\n', "unknown input 'seat.z9'", 'inputs = "seat.z9"'),
        ('[[connections]]\ninputs = "seat.z1"\nto = "cab.z2"\n', "a coordinate, not an input", 'inputs = "seat.z1"'),
        (
            '[[connections]]\ninputs = ["cab.x0", "cab.y0"]\nto = ["seat.z1"]\n',
            "dimension mismatch: 2 input(s)",
            'inputs = ["cab.x0"',
        ),
        ('[[connections]]\ninputs = "cab.phi0"\nto = "seat.z1"\n', "dimension mismatch", 'to = "seat.z1"'),
        (
            '[[connections]]\ninputs = "seat.z0"\nto = "cab.z2"\n',
            "connected twice",
            'inputs = "seat.z0"\nto = "cab.z2"',
        ),
        ('[[connections]]\ninputs = "cab.x0"\nto = "seat.z1 + 0.1"\n', "constant term", 'to = "seat.z1 + 0.1"'),
        ('[[connections]]\ninputs = "cab.x0"\nto = "seat.z1*cab.theta2"\n', "not linear", 'to = "seat.z1*'),
        ('[[connections]]\ninputs = "cab.x0"\nto = "cab.h1"\n', "names none", 'to = "cab.h1"'),
        (
            '[[inputs]]\nname = "w"\n[[connections]]\ninputs = ["cab.z0", "cab.y0"]\nto = ["cab.y0 + w", "cab.z0"]\n',
            "cycle",
            None,
        ),
        ('[[connections]]\ninputs = "cab.x0"\nto = "seat.nope"\n', "unknown name 'seat.nope'", 'to = "seat.nope"'),
        (
            '[[submodels]]\nname = "extra"\nmodel = "no_such_model"\n',
            "no bundled model of that name",
            'model = "no_such_model"',
        ),
        ('[[submodels]]\nname = "cab"\nmodel = "cab5"\n', "duplicate sub-model name", None),
        ('[parameters]\nseat.hh = { derived = "cab.h1" }\n', "unknown sub-model parameter 'seat.hh'", "seat.hh"),
        ('[parameters]\nseat.h = "cab.h1"\n', "tied to others", "seat.h"),
        ('[sets.x]\nsubmodels = { cab = "nope" }\n', "has no set 'nope'", "submodels = {"),
        ('[sets.x]\nsubmodels = { cabin = "optimal" }\n', "unknown sub-model 'cabin'", "submodels = {"),
        ('[[connections]]\ninputs = "cab.x0"\nfrom = "seat.z1"\n', "unknown key 'from'", 'from = "seat.z1"'),
    ],
    ids=[
        "unknown-input",
        "coordinate-not-input",
        "length-mismatch",
        "quantity-mismatch",
        "connected-twice",
        "constant-term",
        "not-linear",
        "not-a-motion",
        "cycle",
        "unknown-output",
        "unknown-submodel",
        "duplicate-prefix",
        "unknown-tie",
        "tie-not-a-table",
        "unknown-sub-set",
        "set-unknown-prefix",
        "unknown-key",
    ],
)
def test_bad_composition_names_file_line_and_valid_choices(extra, message, marker):
    text = BASE + extra
    with pytest.raises(ModelFileError) as info:
        parse_model_text(text, "<string>")
    text_message = str(info.value)
    assert message in text_message
    if marker is not None:
        line = text[: text.index(marker)].count("\n") + 1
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
    out = subprocess.run([sys.executable, "-m", "symride", *args, "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.slow
def test_cli_sets_namespaced_parameters():
    composed = _cli_json("modes", "cab5_bounce_seat", "--set", "seat.K7=9000")
    hand = _cli_json("modes", "cab_seat_bounce", "--set", "K7=9000")
    assert_allclose(
        [m["frequency_hz"] for m in composed["modes"]], [m["frequency_hz"] for m in hand["modes"]], rtol=1e-12
    )
    assert [m["coordinate"] for m in composed["modes"]][-1] == "seat.z1"


@pytest.mark.slow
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


# ---------------------------------------------------------------- issue 22: the size of a whole composition
_MANY_LINKS = (
    """name = "many_links"
[[coordinates]]
name = "z1"
[[inputs]]
name = "z0"
[parameters]
m = { quantity = "mass" }
k = { quantity = "stiffness" }
[[bodies]]
name = "mass"
mass = "m"
translation = ["z1"]
"""
    + "".join(f'[[links]]\nname = "l{i}"\ndeflection = "z1 - z0"\nspring = "k"\n' for i in range(17))
    + """
[sets.nominal]
values = { m = 1.0, k = 1000.0 }
"""
)


def _nested(folder, widths, leaf="seat_bounce"):
    """Files ``level1.toml`` ... composing *widths[i]* copies of the level below; returns the outermost."""
    below = leaf
    for depth, width in enumerate(widths, 1):
        text = f'name = "level{depth}"\n' + "".join(
            f'[[submodels]]\nname = "s{i}"\nmodel = "{below}"\n' for i in range(width)
        )
        (folder / f"level{depth}.toml").write_text(text)
        below = f"level{depth}.toml"
    return folder / below


@pytest.mark.parametrize(
    "widths, leaf, message",
    [
        ((32, 32), "seat_bounce", "1024 plain models (at most 64, MAX_COMPOSED_LEAVES)"),
        ((8, 8, 8), "seat_bounce", "512 plain models"),
        ((16, 16, 16), "seat_bounce", "4096 plain models"),
        ((32, 32, 32, 32, 32), "seat_bounce", "33554432 plain models"),
        ((32,), "cab5", "160 coordinates (at most 128, MAX_COMPOSED_DOF)"),
        ((16,), "many_links.toml", "272 links (at most 256, MAX_COMPOSED_LINKS)"),
    ],
    ids=["32x32", "8x8x8", "16x16x16", "32^5", "32-cab5-dof", "links"],
)
def test_a_composition_too_large_in_all_is_refused_before_deriving(tmp_path, widths, leaf, message):
    (tmp_path / "many_links.toml").write_text(_MANY_LINKS)
    top = _nested(tmp_path, widths, leaf)
    t0 = time.perf_counter()
    with pytest.raises(ModelFileError, match="expands to") as info:
        symride.load(top)
    assert time.perf_counter() - t0 < 5.0  # nothing derived: the files alone are read
    text = str(info.value)
    assert message in text and "docs/model-files.md" in text and str(top) in text
    assert f"{widths[-1]} x " in text  # where the total comes from: the sub-models counted


@pytest.mark.parametrize(
    "widths", [(2, 2, 2, 2, 2, 2), (32, 32, 32, 32, 32, 32), (1, 1, 1, 1, 1, 1, 1)], ids=["2^6", "32^6", "1^7"]
)
def test_nesting_too_deep_is_refused_before_walking_the_tree(tmp_path, widths):
    top = _nested(tmp_path, widths)
    t0 = time.perf_counter()
    with pytest.raises(ModelFileError, match="nest deeper than 6") as info:
        symride.load(top)
    assert time.perf_counter() - t0 < 5.0
    assert len(info.value.problems) == 1 and f"{top} -> " in str(info.value)  # the chain from the top file


def test_composition_size_counts_every_level_from_the_files(tmp_path):
    top = _nested(tmp_path, (3, 2), "cab5")
    size, parts = composition_size({"submodels": [{"name": "a", "model": top.name}]}, str(tmp_path / "x.toml"))
    assert size == CompositionSize(leaves=6, dof=30, links=36)  # cab5: 5 coordinates, 6 links
    assert [(n, s.leaves) for n, _, s in parts] == [("a", 6)]


def test_a_composition_within_the_bounds_still_loads(tmp_path):
    model = symride.load(_nested(tmp_path, (4, 2)))
    assert model.symbolic.dof == 8 * 2  # 8 bounce seats of 2 coordinates


def test_compose_models_refuses_too_many_coordinates_itself():
    cab = symride.load("cab5").symbolic
    parts = [namespace_model(cab, f"c{i}") for i in range(MAX_COMPOSED_DOF // cab.dof + 1)]
    with pytest.raises(ModelError, match=r"130 coordinates .*at most 128"):
        compose_models("big", parts, {})


@pytest.mark.parametrize("name", ["tractor_cab_seat", "cab5_bounce_seat", "cab5"], ids=lambda n: n)
def test_composition_size_from_the_files_matches_the_derived_model(name):
    size, _ = composition_size({"submodels": [{"name": "a", "model": name}]}, "<text>")
    model = symride.load(name).symbolic
    assert (size.dof, size.links) == (model.dof, len(model.links))


@pytest.mark.parametrize(
    "count, message", [(12, "132 coordinates"), (32, "96 plain models")], ids=["12-chains-dof", "32-chains-leaves"]
)
def test_a_model_given_as_text_is_bounded_too(count, message):
    text = 'name = "many"\n' + "".join(
        f'[[submodels]]\nname = "t{i}"\nmodel = "tractor_cab_seat"\n' for i in range(count)
    )
    with pytest.raises(ModelFileError, match="expands to") as info:
        parse_model_text(text, "<text>")
    assert message in str(info.value) and f"{count} x 'tractor_cab_seat' (each 3 plain models, 11 coordinates" in str(
        info.value
    )

"""Model files: format, every problem reported with file and line, extends."""

import textwrap

import pytest

import symride
from conftest import cab_seat_composition_text
from symride._names import NAME_RULE
from symride.errors import ModelError, ModelFileError, ModelNotFoundError, UnsafeExpressionError
from symride.modelfile.builder import ModelBuilder
from symride.modelfile.loader import parse_model_text
from symride.ride import RideError

GOOD = textwrap.dedent("""
    name = "sdof"
    title = "mass on a mount"
    [[coordinates]]
    name = "x"
    [[inputs]]
    name = "x0"
    [parameters]
    m = { quantity = "mass", description = "mass" }
    k = { quantity = "stiffness" }
    c = { quantity = "damping" }
    [[bodies]]
    name = "mass"
    mass = "m"
    translation = ["x"]
    [[links]]
    name = "mount"
    deflection = "x - x0"
    spring = "k"
    damper = "c"
    [sets.nominal]
    values = { m = 100.0, k = 40000.0, c = 400.0 }
""")


def write(tmp_path, text, name="model.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_good_file_loads(tmp_path):
    model = symride.load(write(tmp_path, GOOD))
    assert model.name == "sdof" and model.dof == 1
    assert float(model.numeric().K[0, 0]) == 40000.0


def test_toml_syntax_error_names_file_and_line(tmp_path):
    path = write(tmp_path, GOOD.replace('title = "mass on a mount"', 'title = "unclosed'))
    with pytest.raises(ModelFileError, match=rf"{path}:3: not valid TOML"):
        symride.load(path)


def test_expression_with_call_is_rejected_with_line(tmp_path):
    path = write(tmp_path, GOOD.replace('deflection = "x - x0"', "deflection = \"__import__('os').getcwd()\""))
    with pytest.raises(ModelFileError, match=rf"{path}:18: .*links.mount.deflection.*function call is not allowed"):
        symride.load(path)


def test_unsafe_expression_is_its_own_error_type():
    with pytest.raises(ModelFileError) as info:
        parse_model_text(GOOD.replace('spring = "k"', 'spring = "k.__class__"'))
    assert "attribute access is not allowed" in str(info.value)
    assert issubclass(UnsafeExpressionError, ModelFileError)


def test_every_problem_is_reported_at_once():
    text = (
        GOOD.replace('deflection = "x - x0"', 'deflection = "x - y0"')
        .replace('spring = "k"', 'spring = "kk"')
        .replace("values = { m = 100.0", "values = { m = -1.0, q = 1.0")
    )
    with pytest.raises(ModelFileError) as info:
        parse_model_text(text, "f.toml")
    msg = str(info.value)
    assert "unknown name 'y0'" in msg and "unknown name 'kk'" in msg
    assert "m must be > 0" in msg and "unknown parameter 'q'" in msg
    assert len(info.value.problems) == 4
    assert all(p.startswith("f.toml:") for p in info.value.problems)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("[[bodies]]", "[[bodys]]", "unknown key 'bodys'"),
        ('spring = "k"', 'sprung = "k"', "unknown key 'sprung'"),
        ("values = { m = 100.0, k = 40000.0, c = 400.0 }", "values = { m = 100.0, k = 40000.0 }", "no value for c"),
        ("c = 400.0", 'c = "400"', "plain number"),
        ('k = { quantity = "stiffness" }', 'k = { quantity = "springiness" }', "unknown quantity 'springiness'"),
        ('k = { quantity = "stiffness" }', 'k = { quantity = "stiffness", unit = "N/mm" }', "does not match"),
        ('deflection = "x - x0"', 'deflection = "x*x - x0"', "not linear"),
        ('deflection = "x - x0"', 'deflection = "x - x0 + 0.01"', "constant term"),
        ('deflection = "x - x0"', 'deflection = "x - x"', "identically zero"),
        ('translation = ["x"]', 'translation = ["x0"]', "has no inertia"),
        ('name = "mount"', 'name = "x"', "share one namespace"),
    ],
    ids=[
        "top-key",
        "link-key",
        "missing-value",
        "string-value",
        "quantity",
        "unit",
        "nonlinear",
        "offset",
        "zero-deflection",
        "body-input",
        "name-clash",
    ],
)
def test_malformed_model_file(old, new, message):
    assert old in GOOD
    with pytest.raises(ModelFileError, match=message):
        parse_model_text(GOOD.replace(old, new), "f.toml")


def test_problem_line_points_at_the_offending_key():
    text = GOOD.replace('mass = "m"', 'mass = "mm"')
    with pytest.raises(ModelFileError) as info:
        parse_model_text(text, "f.toml")
    line = int(info.value.problems[0].split(":")[1])
    assert text.splitlines()[line - 1].strip() == 'mass = "mm"'


def test_extends_replaces_by_name_and_merges_sets(tmp_path):
    write(tmp_path, GOOD, "base.toml")
    child = write(
        tmp_path,
        textwrap.dedent("""
        name = "sdof_stiff"
        extends = "base.toml"
        [[links]]
        name = "mount"
        deflection = "x - x0"
        spring = "2*k"
        [sets.nominal]
        values = { k = 1000.0 }
    """),
        "child.toml",
    )
    model = symride.load(child)
    assert model.name == "sdof_stiff"
    num = model.numeric()
    assert float(num.K[0, 0]) == 2000.0 and float(num.C[0, 0]) == 0.0 and float(num.M[0, 0]) == 100.0


def test_extends_cycle_is_an_error(tmp_path):
    write(tmp_path, 'name = "a"\nextends = "b.toml"\n', "a.toml")
    write(tmp_path, 'name = "b"\nextends = "a.toml"\n', "b.toml")
    with pytest.raises(ModelFileError, match="cycle"):
        symride.load(tmp_path / "a.toml")


def test_missing_file_and_unknown_model():
    with pytest.raises(ModelNotFoundError, match="no model file"):
        symride.load("nowhere/model.toml")
    with pytest.raises(ModelNotFoundError, match=r"unknown model 'cab6'.*cab5.*seat_onoff"):
        symride.load("cab6")


def test_not_utf8(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_bytes(b'name = "\xff"\n')
    with pytest.raises(symride.ModelError, match="not UTF-8"):
        symride.load(path)


# ---------------------------------------------------------------- issue 22: names, one pass, close matches
RICH = textwrap.dedent("""
    name = "sdof"
    [[coordinates]]
    name = "x"
    [[inputs]]
    name = "x0"
    [parameters]
    m = { quantity = "mass" }
    k = { quantity = "stiffness" }
    c = { quantity = "damping" }
    kc = { quantity = "stiffness", derived = "2*k" }
    [[bodies]]
    name = "mass"
    mass = "m"
    translation = ["x"]
    [[links]]
    name = "mount"
    deflection = "x - x0"
    spring = "kc"
    damper = "c"
    [[outputs]]
    name = "seat_x"
    expr = "x"
    [sets.nominal]
    values = { m = 100.0, k = 40000.0, c = 400.0 }
    [sets.stiff]
    base = "nominal"
    values = { k = 80000.0 }
    [report]
    transmissibility = [["x0", "seat_x"]]
    [ride]
    operator = { vertical = "seat_x" }
    floor = { vertical = "x0" }
    suspension = ["mount"]
""")


def _problems(text: str) -> list[str]:
    with pytest.raises(ModelFileError) as info:
        parse_model_text(text, "f.toml")
    return info.value.problems


def test_rich_model_loads():
    model = symride.Model(parse_model_text(RICH))
    assert sorted(model.parameter_sets) == ["nominal", "stiff"]
    assert float(model.numeric("stiff").K[0, 0]) == 160000.0


@pytest.mark.parametrize(
    "set_name",
    [
        "bad name",
        "=cmd|' /C calc'!A0",
        "<b>x</b>",
        "a=b",
        "",
        "1abc",
        "class",
        "x" * 65,
        "\u001b[31mred",
        "\u00e9t\u00e9",
        "a.b",
        "+SUM(A1)",
        "@x",
        "-1",
        "a\tb",
    ],
    ids=[
        "space",
        "csv-formula",
        "markup",
        "equals",
        "empty",
        "digit-first",
        "keyword",
        "too-long",
        "escape",
        "non-ascii",
        "dot",
        "plus",
        "at",
        "minus",
        "tab",
    ],
)
def test_parameter_set_names_follow_the_identifier_rule(set_name):
    key = (
        '"' + set_name.replace("\\", "\\\\").replace('"', '\\"').replace("\u001b", "\\u001b").replace("\t", "\\t") + '"'
    )
    text = RICH.replace("[sets.stiff]", f"[sets.{key}]")
    problems = _problems(text)
    assert len(problems) == 1, problems
    line = text[: text.index(f"[sets.{key}]")].count("\n") + 1
    assert problems[0].startswith(f"f.toml:{line}: ")
    assert f"parameter set name {set_name[:60]!r}"[:40] in problems[0]
    assert NAME_RULE in problems[0]
    # what the file supplied is quoted: no raw control character or markup-only text reaches the message
    assert "\u001b" not in problems[0] and "\t" not in problems[0]


@pytest.mark.parametrize(
    "set_name",
    ["bad name", "=cmd|' /C calc'!A0", "<i>", "", "lambda"],
    ids=["space", "csv-formula", "markup", "empty", "keyword"],
)
def test_builder_parameter_set_names_follow_the_identifier_rule(set_name):
    b = ModelBuilder("sdof")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.body("mass", mass="m", translation=["x"])
    b.link("mount", "x - x0", spring="k")
    b.parameter_set("nominal", {"m": 1.0, "k": 1.0})
    b.parameter_set(set_name, {"m": 1.0, "k": 1.0})
    with pytest.raises(ModelError) as info:
        b.build()
    assert len(info.value.problems) == 1 and "parameter set name" in info.value.problems[0]
    assert NAME_RULE in info.value.problems[0]


@pytest.mark.parametrize(
    "value", [True, False, "100", [100.0], {"v": 1.0}, None], ids=["true", "false", "text", "list", "table", "none"]
)
def test_builder_parameter_set_values_are_plain_numbers(value):
    b = ModelBuilder("sdof")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.body("mass", mass="m", translation=["x"])
    b.link("mount", "x - x0", spring="k")
    b.parameter_set("nominal", {"m": value, "k": 1.0})
    with pytest.raises(ModelError) as info:
        b.build()
    assert len(info.value.problems) == 1, info.value.problems  # not also "no value for m"
    assert "values.m: value must be a plain number (not a boolean or text)" in info.value.problems[0]


@pytest.mark.parametrize(
    "toml_value", ["true", "false", '"100"', "[100.0]", "{ v = 1.0 }"], ids=["true", "false", "text", "array", "table"]
)
def test_model_file_values_are_plain_numbers(toml_value):
    problems = _problems(RICH.replace("c = 400.0", f"c = {toml_value}"))
    assert len(problems) == 1, problems
    assert "sets.nominal.values.c: value must be a plain number" in problems[0]


#: one mistake per stage of validation: (old text, new text, what the error says)
MISTAKES = {
    "structure": ('name = "sdof"\n', 'name = "sdof"\ntitel = "x"\n', "unknown key 'titel'; did you mean title?"),
    "type": ('expr = "x"', 'expr = ["x"]', "outputs.seat_x.expr: must be a string or a number, got list"),
    "name": ('name = "mass"', 'name = "ma ss"', "bodies.'ma ss': is not a valid name"),
    "expression": ('damper = "c"', 'damper = "cc"', "unknown name 'cc' in 'cc'; did you mean c"),
    "dimension": ('mass = "m"', 'mass = "k"', "mass should be a mass (kg), but k is a stiffness (N/m)"),
    "linearity": ('deflection = "x - x0"', 'deflection = "x*x - x0"', "is not linear in x"),
    "link": ('suspension = ["mount"]', 'suspension = ["mont"]', "unknown link 'mont'; did you mean mount?"),
    "input": ('[["x0", "seat_x"]]', '[["xr", "seat_x"]]', "unknown input 'xr'; did you mean x0?"),
    "set-value": ("values = { k = 80000.0 }", "values = { k = 80000.0, q = 1.0 }", "unknown parameter 'q'"),
    "set-name": ("[sets.stiff]", '[sets."stiff set"]', "parameter set name 'stiff set' is not a valid name"),
    "set-bool": ("c = 400.0", "c = true", "value must be a plain number"),
}


@pytest.mark.parametrize(
    "stages",
    [
        ("structure", "expression", "dimension", "link", "set-value"),
        ("name", "linearity", "input", "set-name"),
        ("type", "set-bool", "expression", "link"),
        ("structure", "dimension", "set-name"),
        tuple(k for k in MISTAKES if k != "linearity"),
        tuple(MISTAKES),
    ],
    ids=["five-stages", "four-stages", "left-out-output", "three-stages", "ten-at-once", "all-eleven"],
)
def test_every_stage_reports_in_one_pass(stages):
    text = RICH
    for stage in stages:
        old, new, _ = MISTAKES[stage]
        assert text.count(old) == 1, stage
        text = text.replace(old, new)
    problems = _problems(text)
    for stage in stages:
        assert any(MISTAKES[stage][2] in p for p in problems), (stage, problems)
    assert len(problems) == len(stages), problems  # each mistake once, nothing that follows from one
    lines = [int(p.split(":")[1]) for p in problems]
    assert lines == sorted(lines) and all(p.startswith("f.toml:") for p in problems)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('expr = "x"', 'expr = ["x"]', "outputs.seat_x.expr: must be"),  # ride and report name it
        ('derived = "2*k"', 'derived = "2*kk"', "unknown name 'kk'"),  # the spring uses kc
        ('k = { quantity = "stiffness" }', "k = { quantity = 5 }", "parameters.k.quantity: must be a string"),
        ('mass = "m"', "mass = true", "bodies.mass.mass: must be"),  # no "has no inertia"
        ('spring = "kc"', "spring = [1]", "links.mount.spring: must be a coefficient"),  # ride names the link
        ("values = { m = 100.0, k = 40000.0, c = 400.0 }", "values = 5", "must be a table with a values table"),
        ('[[coordinates]]\nname = "x"', '[[coordinates]]\nname = "x"\nquantity = 1', "coordinates.x.quantity: must be"),
        ('name = "sdof"\n', "", "missing top-level name"),
        ('[[bodies]]\nname = "mass"', "[[bodies]]", "entry without name"),
        ('deflection = "x - x0"\n', "", "entry without deflection"),
        ('base = "nominal"', 'base = "nominl"', "unknown base set 'nominl'; did you mean nominal?"),
        ('base = "nominal"', 'base = "stiff"', "sets inherit in a cycle"),
    ],
    ids=[
        "output-type",
        "derived-expression",
        "quantity-type",
        "mass-type",
        "law-type",
        "set-values",
        "coordinate-type",
        "no-model-name",
        "body-without-name",
        "link-without-deflection",
        "unknown-base",
        "base-cycle",
    ],
)
def test_a_left_out_entry_is_reported_once_and_nothing_that_uses_it(old, new, message):
    assert RICH.count(old) == 1
    problems = _problems(RICH.replace(old, new))
    assert len(problems) == 1, problems
    assert message in problems[0]


@pytest.mark.parametrize(
    "old, new, hint",
    [
        ('spring = "kc"', 'spring = "kcc"', "did you mean kc"),
        ('operator = { vertical = "seat_x" }', 'operator = { vertical = "seat_xx" }', "did you mean seat_x?"),
        ('operator = { vertical = "seat_x" }', 'operator = { verticl = "seat_x" }', "did you mean vertical?"),
        ('floor = { vertical = "x0" }', 'floor = { vertical = "xo" }', "did you mean x or x0?"),
        ('base = "nominal"', 'base = "nominl"', "did you mean nominal?"),
        ("values = { k = 80000.0 }", "values = { kk = 80000.0 }", "did you mean k"),
        ("[sets.stiff]", '[sets.stiff.assumed]\nmm = "a guess"\n[sets.stiff]', "did you mean m?"),
        (
            'k = { quantity = "stiffness" }',
            'k = { quantity = "stifness" }',
            "did you mean stiffness or cubic_stiffness?",
        ),
        ('[["x0", "seat_x"]]', '[["X0", "seat_x"]]', "did you mean x0?"),
        ('[["x0", "seat_x"]]', '[["x0", "seatx"]]', "did you mean seat_x?"),
        ('suspension = ["mount"]', 'suspension = ["Mount"]', "did you mean mount?"),
        ('damper = "c"', 'dampr = "c"', "did you mean damper?"),
        ('[[coordinates]]\nname = "x"', '[[coordinates]]\nname = "x"\nquantity = "rotaton"', "did you mean rotation?"),
        ('damper = "c"', 'damper = "c"\nstop = { Ks = "k", travell = "1" }', "did you mean travel?"),
        ('name = "sdof"\n', 'name = "sdof"\nextends = "cab55"\n', "did you mean cab5?"),
        ("[ride]", '[ride]\nsuspenson = ["mount"]', "did you mean suspension?"),
    ],
    ids=[
        "expression",
        "ride-output",
        "ride-axis",
        "ride-floor",
        "set-base",
        "set-value",
        "set-assumed",
        "quantity",
        "report-input",
        "report-output",
        "ride-link",
        "law-key",
        "coordinate-quantity",
        "law-table-key",
        "extends",
        "ride-key",
    ],
)
def test_unknown_names_get_the_closest_valid_ones(old, new, hint):
    assert RICH.count(old) == 1
    problems = _problems(RICH.replace(old, new))
    assert any(hint in p for p in problems), problems


@pytest.mark.parametrize(
    "name, hint",
    [
        ("zr", "did you mean z0 for zr?"),
        ("z_0", "did you mean z0 for z_0?"),
        ("Z0", "did you mean z0 for Z0?"),
        ("zb", "did you mean z0 for zb?"),
        ("base", "drives an input named z0"),
        ("y0", "they take axis y"),
    ],
    ids=["zr", "underscore", "capital", "zb", "no-close-name", "other-axis"],
)
def test_an_input_no_excitation_drives_says_how_inputs_are_named(name, hint):
    text = RICH.replace('"x0"', f'"{name}"').replace("x - x0", f"x - {name}")
    model = symride.Model(parse_model_text(text))
    with pytest.raises(RideError) as info:
        symride.assess_ride(model, "iso_tractor_class2")
    message = str(info.value)
    assert f"drives none of the inputs {name}" in message and "z0 takes axis z" in message and hint in message


COMPOSED_BASE = cab_seat_composition_text("two")


@pytest.mark.parametrize(
    "extra, messages",
    [
        (
            '[[connections]]\ninputs = "seat.z9"\nto = "cab.z2"\n[sets."my set"]\nsubmodels = { cabin = "optimal" }\n',
            [
                "unknown input 'seat.z9'",
                "parameter set name 'my set'",
                "unknown sub-model 'cabin'; did you mean cab?",
                "sub-model cab (cab5) has no set 'my set'",
                "sub-model seat (bounce_seat_rigid_operator) has no set",
            ],
        ),
        (
            '[[connections]]\ninputs = "cab.x0"\nto = "seat.nope"\n[parameters]\nseat.hh = { derived = "cab.h1" }\n'
            '[ride]\noperator = { vertical = "seat.z11" }\n',
            [
                "unknown name 'seat.nope'",
                "unknown sub-model parameter 'seat.hh'; did you mean seat.h",
                "unknown output 'seat.z11'; did you mean seat.z1",
            ],
        ),
        (
            '[[connections]]\ninputz = "cab.x0"\nto = "seat.z1"\n[sets.nominal]\nbase = "optimall"\n',
            [
                "unknown key 'inputz'; did you mean inputs?",
                "a connection needs",
                "unknown base set 'optimall' (valid: nominal)",
            ],
        ),
    ],
    ids=["connection-set-source", "connection-tie-ride", "connection-key-base"],
)
def test_a_composed_file_reports_every_stage_in_one_pass(extra, messages):
    problems = _problems(COMPOSED_BASE + extra)
    for message in messages:
        assert any(message in p for p in problems), (message, problems)
    assert len(problems) == len(messages), problems


# --------------------------------------------------------------------------- set sources (issue 23)
SOURCED = GOOD + textwrap.dedent("""
    [sets.table]
    base = "nominal"
    values = { k = 8500.0, c = 200.0 }
    [sets.table.sources]
    k = ["Table 5.1, K_z = 8.5 kN/m: BOUNCE 24.0", "Table 5.1, F_z = 10 N: BOUNCE 24.0"]
    c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"
""")


def test_a_set_records_the_cells_its_values_come_from():
    s = parse_model_text(SOURCED, "f.toml").sets["table"]
    assert s.sources == {
        "k": ("Table 5.1, K_z = 8.5 kN/m: BOUNCE 24.0", "Table 5.1, F_z = 10 N: BOUNCE 24.0"),
        "c": ("Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1",),
    }
    assert s.values["k"] == 8500.0 and parse_model_text(SOURCED, "f.toml").sets["nominal"].sources == {}


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"', 'c = "the middle value"', "names no cell"),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            'c = "Table 5.1, C_z = 200: BOUNCE 24.1"',
            "names no cell",
        ),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: HEAVE 24.1"',
            "names no cell",
        ),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            'c = "Table 5.1, C_z = 800 Ns^2/m^2: BOUNCE 11.0"',
            r"c = 200, but no cell it cites prints that value \(Table 5.1 C_z = 800\)",
        ),
        (
            'k = ["Table 5.1, K_z = 8.5 kN/m: BOUNCE 24.0", "Table 5.1, F_z = 10 N: BOUNCE 24.0"]',
            'k = ["Table 5.1, K_z = 8.5 N/m: BOUNCE 24.0"]',
            "k = 8500, but no cell it cites prints that value",
        ),
        ('c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"', "c = 200.0", "must be a cited cell or an array"),
        ('c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"', "c = []", "must be a cited cell or an array"),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            "c = [" + ", ".join(['"Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"'] * 9) + "]",
            "1 to 8 of them",
        ),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            'cc = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            "source for unknown parameter 'cc'; did you mean c",
        ),
        (
            'c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"',
            "",
            "set table cites the thesis' cells, so every value it sets needs a source or an assumption: none for c",
        ),
        ("[sets.table.sources]", "[sets.table.sourcez]", "unknown key 'sourcez'"),
    ],
    ids=[
        "prose",
        "no-unit",
        "unknown-column",
        "other-row",
        "unit-prefix",
        "number",
        "empty",
        "too-many",
        "unknown-parameter",
        "value-without-source",
        "misspelt-key",
    ],
)
def test_sources_that_name_no_cell_or_not_the_value_are_refused(old, new, message):
    assert old in SOURCED
    with pytest.raises(ModelFileError, match=message) as info:
        parse_model_text(SOURCED.replace(old, new), "f.toml")
    line = int(info.value.problems[0].split(":")[1])
    assert line > SOURCED.count("\n") - 6  # reported where the set is written


def test_an_assumption_stands_for_a_source():
    text = (
        SOURCED.replace('c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"', "")
        + '[sets.table.assumed]\nc = "the table does not fix it"\n'
    )
    s = parse_model_text(text, "f.toml").sets["table"]
    assert "c" not in s.sources and s.assumed["c"] == "the table does not fix it"


def test_every_source_problem_at_once():
    text = SOURCED.replace('c = "Table 5.1, C_z = 200 Ns^2/m^2: BOUNCE 24.1"', 'c = "prose"').replace(
        '"Table 5.1, K_z = 8.5 kN/m: BOUNCE 24.0", ', '"Table 5.1, K_z = 7 kN/m: BOUNCE 24.1", '
    )
    with pytest.raises(ModelFileError) as info:
        parse_model_text(
            text.replace('"Table 5.1, F_z = 10 N: BOUNCE 24.0"', '"Table 5.1, F_z = 10 N: BOUNCE 2"'), "f.toml"
        )
    assert len(info.value.problems) == 2


def test_sources_merge_through_extends_and_follow_overrides(tmp_path):
    write(tmp_path, SOURCED, "base.toml")
    child = write(
        tmp_path,
        textwrap.dedent("""
        name = "sdof_child"
        extends = "base.toml"
        [sets.table]
        values = { c = 800.0 }
        [sets.table.sources]
        c = "Table 5.1, C_z = 800 Ns^2/m^2: BOUNCE 11.0"
    """),
        "child.toml",
    )
    model = symride.load(child)
    assert model.spec.sets["table"].sources["c"] == ("Table 5.1, C_z = 800 Ns^2/m^2: BOUNCE 11.0",)
    assert "k" in model.spec.sets["table"].sources
    stiff = model.variant(k=9000.0)
    assert "k" not in stiff.spec.sets["table"].sources and "c" in stiff.spec.sets["table"].sources


@pytest.mark.parametrize(
    "cell, value",
    [
        ("Table 5.3, K_1 to K_2 = 10 KN/m: BOUNCE 2.1", 10000.0),
        ("Fig. 5.28 annotation, C_6 = 1.75 kNs/m", 1750.0),
        ("Table 5.2, K_phi = 3 kN/m: ROLL 3.2", 3000.0),
    ],
    ids=["table-range-label", "annotation", "rotational-printed-in-kN-per-m"],
)
def test_builder_sources_take_the_thesis_spellings(cell, value):
    b = ModelBuilder("sdof")
    b.coordinate("x")
    b.input("x0")
    b.parameter("m", "mass")
    b.parameter("k", "stiffness")
    b.body("mass", mass="m", translation=["x"])
    b.link("mount", "x - x0", spring="k")
    b.parameter_set("table", {"m": 1.0, "k": value}, sources={"k": cell}, assumed={"m": "any"})
    assert b.build().sets["table"].sources == {"k": (cell,)}

"""LaTeX and MathML of the equations of motion."""

import xml.dom.minidom

import pytest
import sympy as sp

import symride
from conftest import BUNDLED
from symride.modelfile.loader import parse_model_text
from symride.symbolic import printing


@pytest.mark.slow
@pytest.mark.parametrize("name", BUNDLED)
def test_one_equation_per_coordinate(models, name):
    model = models[name]
    assert len(model.mathml()) == model.dof
    for block in model.mathml():
        xml.dom.minidom.parseString(block)
    latex = model.latex()
    assert latex.count("&=") == model.dof + len(model.derived_parameters)


def test_display_names_and_dots(models):
    latex = models["seat_roll"].latex()
    assert "\\ddot{\\phi}_{f}" in latex and "\\dot{\\phi}_{1}" in latex
    assert "J_{\\phi}" in latex  # derived parameter shown by its display name
    mathml = "".join(models["seat_roll"].mathml())
    assert '<mover accent="true"><mi>&#966;</mi><mo>&#168;</mo></mover>' in mathml


def test_nonlinear_forces_appear(models):
    latex = models["seat_bounce"].latex()
    assert "\\operatorname{sign}" in latex and "\\left|" in latex


# ---------------------------------------------------------------- issue 22: a user's own names


#: a quarter car named as a user names it: no display names, names of several letters
QUARTER_CAR = """
name = "qcar"
[[coordinates]]
name = "zb"
[[coordinates]]
name = "zu"
[[inputs]]
name = "zo"
[parameters]
mb = { quantity = "mass" }
mw = { quantity = "mass" }
ks = { quantity = "stiffness" }
cs = { quantity = "damping" }
Kst = { quantity = "stiffness" }
kt2 = { quantity = "stiffness", derived = "2*ks" }
J_phiphi = { quantity = "stiffness" }
[[bodies]]
name = "body"
mass = "mb"
translation = ["zb"]
[[bodies]]
name = "wheel"
mass = "mw"
translation = ["zu"]
[[links]]
name = "susp"
deflection = "zb - zu"
spring = "kt2"
damper = "cs"
[[links]]
name = "tyre"
deflection = "zu - zo"
spring = "Kst"
[[links]]
name = "bump"
deflection = "zb - zo"
spring = "J_phiphi"
[sets.nominal]
values = { mb = 400.0, mw = 40.0, ks = 2e4, cs = 1500.0, Kst = 2e5, J_phiphi = 10.0 }
"""


@pytest.fixture(scope="module")
def quarter_car():
    return symride.Model(parse_model_text(QUARTER_CAR))


@pytest.mark.parametrize(
    "fragment",
    [
        r"\mathrm{cs} \, \dot{\mathrm{zb}}",  # a parameter times a rate: two identifiers, a thin space
        r"\mathrm{Kst} \, \mathrm{zo}",  # the input term on the right
        r"\mathrm{mb} \, \ddot{\mathrm{zb}}",  # the dots over the whole name
        r"\ddot{\mathrm{zu}}",
        r"\mathrm{kt}_{2} &= 2 \, \mathrm{ks}",  # trailing digits a subscript; numbers a thin space apart
        r"J_{\phi\phi}",  # a run of Greek names is the letters
    ],
    ids=["parameter-rate", "parameter-input", "mass-acceleration", "ddot", "derived", "greek-run"],
)
def test_latex_prints_each_name_as_one_identifier(quarter_car, fragment):
    assert fragment in quarter_car.latex()


@pytest.mark.parametrize(
    "run_together",
    ["cszb", "Kstzo", "cs zb", "Kst zo", r"\dot{z}u", r"\dot{zu}", r"\dot{zb}", "mb zb", r"\mathrm{cs} \mathrm"],
    ids=[
        "cszb",
        "Kstzo",
        "cs-space-zb",
        "Kst-space-zo",
        "dot-in-middle",
        "dot-over-letters",
        "dot-over-zb",
        "mb-zb",
        "no-separator",
    ],
)
def test_latex_never_runs_names_together(quarter_car, run_together):
    assert run_together not in quarter_car.latex()


@pytest.mark.parametrize(
    "fragment",
    [
        '<mi>cs</mi><mo>&#8290;</mo><mover accent="true"><mi>zb</mi><mo>&#729;</mo></mover>',
        "<mi>Kst</mi><mo>&#8290;</mo><mi>zo</mi>",
        '<mover accent="true"><mi>zu</mi><mo>&#168;</mo></mover>',
        "<msub><mi>kt</mi><mi>2</mi></msub>",
        "<msub><mi>J</mi><mrow><mi>&#966;</mi><mi>&#966;</mi></mrow></msub>",
        "<mo>&#8722;</mo>",
    ],
    ids=["parameter-rate", "parameter-input", "ddot", "subscript", "greek-run", "minus"],
)
def test_mathml_prints_each_name_as_one_identifier(quarter_car, fragment):
    mathml = "".join(quarter_car.mathml()) + "".join(printing.mathml_matrix_form(quarter_car.symbolic).values())
    assert fragment in mathml


@pytest.mark.parametrize("name", [*BUNDLED, "qcar"])
def test_mathml_minus_is_the_minus_sign(models, quarter_car, name):
    model = quarter_car if name == "qcar" else models[name]
    blocks = (
        model.mathml()
        + list(printing.mathml_matrix_form(model.symbolic).values())
        + printing.mathml_derived(model.symbolic)
    )
    text = "".join(blocks)
    assert "<mo>-</mo>" not in text and "<mn>-" not in text and "&#8722;" in text
    for block in blocks:
        xml.dom.minidom.parseString(block)


@pytest.mark.parametrize(
    "expr, tex, ml",
    [
        ("zbdot", r"\dot{\mathrm{zb}}", '<mover accent="true"><mi>zb</mi><mo>&#729;</mo></mover>'),
        ("theta2", r"\theta_{2}", "<msub><mi>&#952;</mi><mi>2</mi></msub>"),
        ("K_s^z", "K^{z}_{s}", "<msubsup><mi>K</mi><mi>s</mi><mi>z</mi></msubsup>"),
        (
            "phidot_f",
            r"\dot{\phi}_{f}",
            '<msub><mover accent="true"><mi>&#966;</mi><mo>&#729;</mo></mover><mrow><mi>f</mi></mrow></msub>',
        ),
        ("u_suspension", r"u_{\mathrm{suspension}}", "<msub><mi>u</mi><mi>suspension</mi></msub>"),
        ("x", "x", "<mi>x</mi>"),
        ("Mu", r"\mathrm{Mu}", "<mi>Mu</mi>"),
        ("Mu_s", r"\mathrm{Mu}_{s}", "<msub><mi>Mu</mi><mi>s</mi></msub>"),
        ("Kappa2", r"\mathrm{Kappa}_{2}", "<msub><mi>Kappa</mi><mi>2</mi></msub>"),
        ("Phi", r"\Phi", "<mi>&#934;</mi>"),
        ("mu", r"\mu", "<mi>&#956;</mi>"),
    ],
    ids=[
        "rate-of-long-name",
        "greek-digit",
        "display-sub-sup",
        "display-rate",
        "long-subscript",
        "one-letter",
        "capital-mu-is-not-M",
        "capital-mu-subscript",
        "capital-kappa-digit",
        "capital-phi",
        "small-mu",
    ],
)
def test_one_symbol(expr, tex, ml):
    sym = sp.Symbol(expr)
    assert printing.latex(sym) == tex
    assert printing.mathml(sym) == f"<math>{ml}</math>"


@pytest.mark.parametrize(
    "value, ml", [(-1.5, "<mo>&#8722;</mo><mn>1.5</mn>"), (-2, "<mo>&#8722;</mo><mn>2</mn>")], ids=["float", "integer"]
)
def test_negative_numbers_get_the_minus_sign(value, ml):
    assert ml in printing.mathml(
        sp.Float(value) * sp.Symbol("k") if isinstance(value, float) else sp.Integer(value) * sp.Symbol("k")
    )


@pytest.mark.parametrize(
    "name",
    ["Alpha", "Beta", "Epsilon", "Zeta", "Eta", "Iota", "Kappa", "Mu", "Nu", "Omicron", "Rho", "Tau", "Chi", "omicron"],
)
def test_greek_names_drawn_as_latin_letters_print_as_the_name(name):
    """SymPy draws capital Mu as M (and Rho as P): a mass named Mu beside one named M read as two M's."""
    assert printing.latex(sp.Symbol(name)) == rf"\mathrm{{{name}}}"
    assert printing.mathml(sp.Symbol(name)) == f"<math><mi>{name}</mi></math>"
    assert printing.latex(sp.Symbol("M") * sp.Symbol(name)) != printing.latex(sp.Symbol("M") ** 2)

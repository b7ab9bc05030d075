"""Report recipes: grids, overrides and named variants; every problem with its file:line before any work."""

import pytest

import symride
from conftest import one_dof_model_text
from symride.cli import main
from symride.report.recipe import (
    MAX_VARIANTS,
    RecipeError,
    ReportRecipe,
    is_recipe_file,
    load_recipe,
    plan_variants,
    recipe_models,
)

GRID = """
title = "K7 x C7"
models = ["cab_seat_bounce"]
sets = ["optimal"]
excitations = ["thesis_fit"]
analyses = ["modes", "ride"]
overrides = { M0 = 80 }
vary = { K7 = [6000, 8000, 10000], C7 = [100, 200, 400] }

[[variants]]
name = "soft_seat"
model = "seat_bounce"
overrides = { Kz = 5000 }
"""


@pytest.fixture()
def grid_file(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(GRID)
    return path


def test_grid_overrides_and_variants_are_planned_in_order(grid_file):
    recipe = load_recipe(grid_file)
    variants = plan_variants(recipe, recipe_models(recipe))
    assert len(variants) == 9 + 1
    assert [v.label for v in variants[:2]] == ["cab_seat_bounce (K7=6000, C7=100)", "cab_seat_bounce (K7=6000, C7=200)"]
    assert variants[0].slug == "cab_seat_bounce_K7-6000_C7-100"
    v = variants[5]
    assert v.overrides == {"M0": 80.0, "K7": 8000.0, "C7": 400.0}
    assert v.model.values("optimal")["K7"] == 8000.0 and v.model.values("optimal")["M0"] == 80.0
    assert v.base is symride.load("cab_seat_bounce") and v.model.symbolic is v.base.symbolic  # not derived again
    last = variants[-1]
    assert last.label == "soft_seat" and last.overrides == {"M0": 80.0, "Kz": 5000.0}


def test_model_variant_applies_overrides_to_every_set_and_accumulates():
    base = symride.load("seat_bounce")
    v = base.variant(Kz=9000.0).variant(Cz=300.0)
    assert v.overrides == {"Kz": 9000.0, "Cz": 300.0}
    for name in base.parameter_sets:
        assert v.values(name)["Kz"] == 9000.0 and v.values(name)["Cz"] == 300.0
    assert base.values("optimal")["Kz"] != 9000.0  # the base is untouched
    assert "With Kz = 9000" in v.parameter_sets["optimal"].description


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"Kq": 1.0}, "unknown parameter.*Kq.*valid: M0"),
        ({"Kz": float("nan")}, "must be finite numbers"),
        ({"Kz": True}, "must be finite numbers"),
    ],
    ids=["unknown", "nan", "bool"],
)
def test_model_variant_rejects_bad_overrides(overrides, match):
    with pytest.raises(ValueError, match=match):
        symride.load("seat_bounce").variant(**overrides)


@pytest.mark.parametrize(
    "text, match",
    [
        ('models = ["nosuch"]', r":1: models: unknown model 'nosuch'.*valid: cab5"),
        ('models = ["cab5"]\nsets = ["optimall"]', r":2: sets: parameter set 'optimall'.*did you mean optimal"),
        ('models = ["cab5"]\nvary = { K9 = [1, 2] }', r":2: vary: K9 is not a parameter of model 'cab5'.*valid: Mc"),
        ('models = ["cab5"]\noverrides = { K1 = "soft" }', r":2: overrides: K1 must be a finite number"),
        ('models = ["cab5"]\nvary = { K1 = [] }', r"vary: K1 must be a list of 1 to 100"),
        ('models = ["cab5"]\n\n[[variants]]\nname = "x"\nmodel = "nosuch"', r":3: variants: x: unknown model"),
        (
            'models = ["cab5"]\n\n[[variants]]\nname = "x"\nmodel = "cab5"\noverrides = { Kz = 1 }',
            r":3: variants: x: overrides: Kz is not a parameter of model 'cab5'",
        ),
        ('models = ["cab5"]\n\n[[variants]]\nname = "x y"\nmodel = "cab5"', r"must be a plain name"),
        ('models = ["cab5"]\nanalyses = ["modes", "rides"]', r"unknown analyses rides; did you mean ride"),
        ('modles = ["cab5"]', r":1: modles: unknown key; did you mean models"),
        ('models = ["cab5"]\nexcitations = ["nope"]', r":2: excitations: 'nope'"),
        ('models = ["cab5"]\nspeeds = [1, "x"]', r":2: speeds: must be a list of speeds in m/s"),
        ('models = ["cab5"]\nspeeds = [0.0, 3.0]', r"speeds must be 1 to 50 numbers from 0.1 to 30 m/s"),
    ],
    ids=[
        "model",
        "set",
        "vary-param",
        "override-type",
        "vary-empty",
        "variant-model",
        "variant-param",
        "variant-name",
        "analysis",
        "key",
        "excitation",
        "speeds-type",
        "speeds-range",
    ],
)
def test_recipe_errors_name_file_line_and_valid_choices(tmp_path, text, match):
    path = tmp_path / "r.toml"
    path.write_text(text)
    with pytest.raises(RecipeError, match=match):
        recipe = load_recipe(path)
        plan_variants(recipe, recipe_models(recipe))


def test_every_problem_is_reported_at_once(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text('models = ["cab5"]\nsets = ["nope"]\nvary = { K9 = [1] }\nexcitations = ["nope"]\n')
    recipe = load_recipe(path)
    with pytest.raises(RecipeError) as err:
        plan_variants(recipe, recipe_models(recipe))
    assert len(err.value.problems) >= 3


def test_grid_size_is_bounded():
    with pytest.raises(RecipeError, match=f"more than {MAX_VARIANTS} pages"):
        ReportRecipe(models=("cab5",), vary={"K1": tuple(range(1, 30)), "K2": tuple(range(1, 30))})


def test_recipe_and_model_files_are_told_apart(tmp_path, grid_file):
    model = tmp_path / "m.toml"
    model.write_text(open(symride.load("seat_bounce").source).read())
    broken = tmp_path / "broken.toml"
    broken.write_text("title = [")
    assert is_recipe_file(grid_file) and not is_recipe_file(model) and is_recipe_file(broken)
    assert not is_recipe_file(tmp_path / "absent.toml")


def test_bundled_default_and_recipe_fields():
    recipe = ReportRecipe()
    assert recipe.bundled_default and [m.name for m in recipe_models(recipe)] == symride.bundled_models()
    fields = ReportRecipe(models=("cab5",), vary={"K1": (1.0, 2.0)}).fields()
    assert fields["vary"] == {"K1": [1.0, 2.0]} and fields["models"] == ["cab5"]


def test_files_a_recipe_names_are_read_from_its_folder(tmp_path, monkeypatch):
    study = tmp_path / "study"
    study.mkdir()
    (study / "mine.toml").write_text(open(symride.load("seat_lateral").source).read())
    (study / "r.toml").write_text('models = ["mine.toml", "cab5"]\n\n[[variants]]\nname = "v"\nmodel = "mine.toml"\n')
    monkeypatch.chdir(tmp_path)  # not the recipe's folder
    recipe = load_recipe(study / "r.toml")
    assert recipe.models == (str(study / "mine.toml"), "cab5") and recipe.variants[0].model == str(study / "mine.toml")
    assert [m.name for m in recipe_models(recipe)] == ["seat_lateral", "cab5"]


# ---------------------------------------------------------------- issue 22: models without the default sets

#: set tables of the hostile model files: only nominal, only a custom name, two custom names, optimal only
SET_CASES = {
    "only-nominal": (["nominal"], ["nominal"], "nominal"),
    "only-custom": (["stiff"], ["stiff"], "stiff"),
    "two-custom": (["soft", "stiff"], ["soft", "stiff"], "soft"),
    "only-optimal": (["optimal"], ["optimal"], "optimal"),
}


def _model_file(folder, sets):
    text = one_dof_model_text({name: {"M": 100.0, "K": 15791.367 * (k + 1), "C": 400.0} for k, name in enumerate(sets)})
    path = folder / "one_dof.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", SET_CASES, ids=list(SET_CASES))
def test_a_model_file_is_reported_in_the_sets_it_has(tmp_path, case):
    """`symride report MODEL.toml` refused every file without an `optimal` set (a regression)."""
    sets, analysed, ride = SET_CASES[case]
    model = symride.load(str(_model_file(tmp_path, sets)))
    recipe = ReportRecipe()
    (variant,) = plan_variants(recipe, [model])
    assert recipe.model_sets(variant.model) == analysed
    assert recipe.model_ride_set(variant.model) == ride
    note = recipe.ride_set_note(variant.model)
    assert (note is None) == (ride == "optimal")
    if note:
        assert "no parameter set 'optimal'" in note and f"assessed in '{ride}'" in note


@pytest.mark.slow
@pytest.mark.parametrize("case", ["only-nominal", "only-custom", "two-custom"])
def test_cli_reports_a_model_file_without_optimal_and_warns_about_the_ride_set(tmp_path, capsys, case):
    sets, _, ride = SET_CASES[case]
    path = _model_file(tmp_path, sets)
    code = main(["report", str(path), "--out", str(tmp_path / "out"), "--no-cache", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "symride: warning: one_dof: no parameter set 'optimal'" in err and f"assessed in '{ride}'" in err
    index = (tmp_path / "out" / "index.html").read_text()
    assert "Not in the ride set" in index and f"assessed in &#39;{ride}&#39;" in index
    page = (tmp_path / "out" / "one_dof.html").read_text()
    assert f"Ride: thesis_fit ({ride})" in page and "Not in the ride set" in page


@pytest.mark.parametrize(
    "text, match",
    [
        (
            'sets = ["optimal"]',
            r"model 'one_dof' has none of the recipe's parameter sets optimal \(its sets: nominal\)",
        ),
        ('sets = ["nominal", "optimal"]', r"parameter set 'optimal' exists in none of the models"),
        ('ride_set = "optimall"', r"ride_set: 'optimall' exists in none of the models.*their sets: nominal"),
    ],
    ids=["named-sets-missing", "named-default-sets", "named-ride-set"],
)
def test_sets_a_recipe_names_must_exist(tmp_path, text, match):
    """Leniency is for the defaults only: sets and a ride set the recipe names are checked."""
    model = _model_file(tmp_path, ["nominal"])
    path = tmp_path / "r.toml"
    path.write_text(f'models = ["{model.name}"]\n{text}\n')
    recipe = load_recipe(path)
    with pytest.raises(RecipeError, match=match):
        plan_variants(recipe, recipe_models(recipe))


def test_sets_named_in_python_are_checked_too(tmp_path):
    model = symride.load(str(_model_file(tmp_path, ["nominal"])))
    with pytest.raises(RecipeError, match="has none of the recipe's parameter sets optimal"):
        plan_variants(ReportRecipe(sets=("optimal",)), [model])
    assert ReportRecipe(sets=["nominal", "optimal"]).named("sets") is False


@pytest.mark.parametrize("sets", [["nominal"], ["optimal"]], ids=["nominal", "optimal"])
def test_a_model_without_a_ride_section_is_said_to_be_in_no_ride_table(tmp_path, capsys, sets):
    """It used to be left out of every ride table without a word."""
    path = tmp_path / "no_ride.toml"
    path.write_text(
        one_dof_model_text({s: {"M": 100.0, "K": 15791.367, "C": 400.0} for s in sets}, name="no_ride", ride=False)
    )
    code = main(["report", str(path), "--out", str(tmp_path / "out"), "--no-cache", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "symride: warning: no_ride: its model has no [ride] section" in err
    index = (tmp_path / "out" / "index.html").read_text()
    assert 'id="ride-missing-notes"' in index and "no_ride: its model has no [ride] section" in index
    page = (tmp_path / "out" / "no_ride.html").read_text()
    assert "Ride not assessed: no_ride: its model has no [ride] section" in page
    recipe = ReportRecipe(analyses=("modes",))
    assert recipe.ride_section_note(symride.load(str(path))) is None  # no ride asked for: nothing to say

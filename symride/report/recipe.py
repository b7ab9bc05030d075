"""Report recipes: what a batch report shows, and the variants it compares.

A recipe is a small TOML file (see ``reports/README.md``): models (bundled
names or model files), parameter sets, overrides, parameter grids
(``vary = { K7 = [6000, 8000, 10000] }``), named variants, excitations,
analyses, exposure hours and method.  :func:`load_recipe` reads one and
reports every problem at once as ``file:line: key: reason``;
:func:`plan_variants` turns a recipe and its models into the list of
:class:`ReportVariant` the report renders, one page each, checking every
parameter name before anything is computed.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .._io import clip, excerpt, read_user_file
from .._names import did_you_mean
from ..criteria.table import check_criteria
from ..errors import SymrideError
from ..excitation.library import get_excitation
from ..excitation.terrain import MAX_SPEED, MIN_SPEED
from ..model import Model
from ..nonlinear.methods import METHODS, method_problem
from ..registry import bundled_models, load
from ..symbolic.quantities import valid_name

__all__ = [
    "ReportRecipe",
    "RecipeError",
    "ReportVariant",
    "VariantSpec",
    "load_recipe",
    "check_recipe",
    "plan_variants",
    "recipe_models",
    "is_recipe_file",
    "ANALYSES",
    "DEFAULT_SETS",
    "DEFAULT_RIDE_SET",
    "RIDE_METHODS",
    "MAX_RECIPE_BYTES",
    "MAX_REPORT_FREQS",
    "MAX_VARIANTS",
]


class RecipeError(SymrideError, ValueError):
    """A report recipe is malformed or does not fit its models (every problem at once)."""


#: the largest recipe file read, bytes
MAX_RECIPE_BYTES = 256 * 1024
#: at most this many frequencies per transmissibility plot
MAX_REPORT_FREQS = 20_000
#: at most this many variants (pages) per report
MAX_VARIANTS = 500
#: ride methods a recipe may name
RIDE_METHODS = tuple(METHODS)
#: the analyses a page may hold, in page order
ANALYSES = ("modes", "transmissibility", "ride", "speed", "nonlinear", "design")
#: most speeds of a recipe's ride-over-speed section
MAX_RECIPE_SPEEDS = 50


#: the parameter sets and the ride set a recipe analyses unless it names its own
DEFAULT_SETS = ("nominal", "optimal")
DEFAULT_RIDE_SET = "optimal"


@dataclass(frozen=True)
class VariantSpec:
    """A named variant of a recipe: *model* (a bundled name or a model file) with *overrides*."""

    name: str
    model: str
    overrides: Mapping[str, float] = field(default_factory=dict)
    line: int | None = None


@dataclass(frozen=True)
class ReportRecipe:
    """What a report shows.

    Parameters
    ----------
    title : str
    models : sequence of str
        Models to report on (bundled names or model files); empty for all
        bundled models when no ``variants`` are named (the CLI resolves it).
    sets : sequence of str
        Parameter sets to analyse; each model is analysed in those it has
        (:meth:`model_sets`).  When the recipe names its sets, each model must
        have at least one of them (checked by :func:`check_recipe`); when it
        leaves them at the default (:data:`DEFAULT_SETS`), a model with
        neither (a model file with only its own sets) is analysed in all of
        its own sets.
    freq_min, freq_max : float
        Frequency range of the transmissibility plots, Hz (0 < freq_min < freq_max <= 1000).
    n_freq : int
        Number of log-spaced frequencies (2 to :data:`MAX_REPORT_FREQS`).
    excitations : sequence of str
        Excitations of the ride section (names or PSD files); empty for none.
    ride_set : str
        Parameter set of the ride section and of the comparison index; a
        model without it is assessed in the first set it is analysed in
        (:meth:`model_ride_set`), and the index, the page and the CLI say so
        (:meth:`ride_set_note`).
    hours : float
        Daily exposure of the ride section's health evaluation (1 min to 24 h).
    ride_method : str
        ``auto`` (the default: ``eqlin`` for a model with nonlinear laws,
        ``linear`` otherwise), ``linear``, ``eqlin`` or ``simulate`` (see
        :func:`symride.assess_ride`).
    nonlinear_amplitude : float
        Base acceleration of the linearized-vs-integrated comparison, m/s^2.
    nonlinear_sets : sequence of str
        Parameter sets of that comparison (those a model has; a model with
        none of them: its ride set).
    design : bool
        Add the design section: the thesis' sensitivity rows for the model
        under ``thesis_fit`` and the model's bundled optimisation problems
        solved (one start each).  Pages of variants with overrides leave it
        out (the rows and problems are those of the bundled model).
    overrides : mapping of str to float
        Parameter values applied to every model and variant (each model must
        have every parameter named).
    vary : mapping of str to sequence of float
        A full grid: every model of ``models`` becomes one variant per
        combination of the values (each model must have every parameter).
    variants : sequence of VariantSpec
        Named variants (``[[variants]]`` tables: ``name``, ``model``,
        ``overrides``), reported in addition to ``models``.
    analyses : sequence of str
        Which of :data:`ANALYSES` each page holds (default: all of them).
    speeds : sequence of float
        Vehicle speeds, m/s (1 to :data:`MAX_RECIPE_SPEEDS`, each from 0.1 to 30, ``check_speed``'s range):
        each page then has a ride-over-speed section for every excitation
        with a ``speed`` option (``terrain_iso8608_*``, ``iso8608_*``).
    criteria : sequence of str or None
        The criteria of the criteria table each ride section computes and shows (default None: every
        one; :func:`symride.assess_ride`'s ``criteria``).

    Raises
    ------
    RecipeError
        Every value out of range, at once.
    """

    title: str = "symride report"
    models: Sequence[str] = ()
    sets: Sequence[str] = DEFAULT_SETS
    freq_min: float = 0.1
    freq_max: float = 20.0
    n_freq: int = 400
    excitations: Sequence[str] = ("thesis_fit", "iso_tractor_class2")
    ride_set: str = DEFAULT_RIDE_SET
    hours: float = 8.0
    ride_method: str = "auto"
    nonlinear_amplitude: float = 2.0
    nonlinear_sets: Sequence[str] = ("optimal", "bostrom")
    design: bool = True
    overrides: Mapping[str, float] = field(default_factory=dict)
    vary: Mapping[str, Sequence[float]] = field(default_factory=dict)
    variants: Sequence[VariantSpec] = ()
    analyses: Sequence[str] = ANALYSES
    speeds: Sequence[float] = ()
    criteria: Sequence[str] | None = None
    #: the file the recipe came from and the line of each key (error messages only)
    path: str = field(default="", compare=False, repr=False)
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)

    def where(self, key: str) -> str:
        """``file:line: `` of *key* in the recipe file, or ``""`` for a recipe built in Python."""
        if not self.path:
            return ""
        return f"{self.path}:{self.lines[key]}: " if key in self.lines else f"{self.path}: "

    def __post_init__(self):
        problems = []
        finite = all(math.isfinite(x) for x in (self.freq_min, self.freq_max, self.hours, self.nonlinear_amplitude))
        if not finite:
            problems.append("freq_min, freq_max, hours and nonlinear_amplitude must be finite numbers")
        elif not (0 < self.freq_min < self.freq_max <= 1000):
            problems.append(f"need 0 < freq_min < freq_max <= 1000 Hz, got {self.freq_min}, {self.freq_max}")
        if not 2 <= self.n_freq <= MAX_REPORT_FREQS:
            problems.append(f"n_freq must be an integer from 2 to {MAX_REPORT_FREQS}, got {self.n_freq}")
        if not self.sets:
            problems.append("sets must name at least one parameter set")
        if finite and not (1 / 60 <= self.hours <= 24):
            problems.append(f"hours must lie in [1/60, 24] (ISO 2631 exposures), got {self.hours}")
        if finite and not (0 < self.nonlinear_amplitude <= 1000):
            problems.append(f"nonlinear_amplitude must lie in (0, 1000] m/s^2, got {self.nonlinear_amplitude}")
        if method_problem(self.ride_method, RIDE_METHODS, "ride_method"):
            problems.append(method_problem(self.ride_method, RIDE_METHODS, "ride_method"))
        unknown = [a for a in self.analyses if a not in ANALYSES]
        if unknown:
            problems.append(
                f"unknown analyses {', '.join(clip(a) for a in unknown)}{did_you_mean(unknown[0], ANALYSES)}"
                f" (valid: {', '.join(ANALYSES)})"
            )
        for key, value in self.overrides.items():
            if not _finite_number(value):
                problems.append(f"overrides: {clip(key)} must be a finite number, got {clip(repr(value))}")
        for key, values in self.vary.items():
            if not values or len(values) > 100 or not all(_finite_number(v) for v in values):
                problems.append(
                    f"vary: {clip(key)} must be a list of 1 to 100 finite numbers, got {clip(repr(values), 60)}"
                )
        if all(1 <= len(v) <= 100 for v in self.vary.values()):
            grid = math.prod(len(v) for v in self.vary.values())
            count = grid * max(len(self.models), 1) + len(self.variants)
            if count > MAX_VARIANTS:
                problems.append(f"the recipe makes {count} variants, more than {MAX_VARIANTS} pages")
        if len(self.speeds) > MAX_RECIPE_SPEEDS or not all(
            _finite_number(v) and MIN_SPEED <= v <= MAX_SPEED for v in self.speeds
        ):
            problems.append(
                f"speeds must be 1 to {MAX_RECIPE_SPEEDS} numbers from {MIN_SPEED:g} to {MAX_SPEED:g} "
                "m/s, got "
                f"{clip(repr(list(self.speeds)), 60)}"
            )
        if self.criteria is not None:
            try:
                check_criteria(self.criteria, what="criteria name")
            except SymrideError as exc:
                problems += exc.problems
        names = [v.name for v in self.variants]
        for v in self.variants:
            where = f"variants (line {v.line})" if v.line else "variants"
            if not valid_name(v.name):
                problems.append(f"{where}: name {excerpt(v.name)} must be a plain name (letters, digits, _)")
            if names.count(v.name) > 1:
                problems.append(f"{where}: name {v.name!r} is used twice")
            for key, value in v.overrides.items():
                if not _finite_number(value):
                    problems.append(
                        f"{where}: {v.name}: override {clip(key)} must be a finite number, got {clip(repr(value))}"
                    )
        if problems:
            raise RecipeError([f"report recipe: {p}" for p in dict.fromkeys(problems)])

    def named(self, key: str) -> bool:
        """True when the recipe names *key* (``sets``, ``ride_set``): a recipe file has the key, a recipe built
        in Python gives another value than the default."""
        if self.path:
            return key in self.lines
        value = getattr(self, key)
        return (tuple(value) if key == "sets" else value) != {"sets": DEFAULT_SETS, "ride_set": DEFAULT_RIDE_SET}[key]

    def model_sets(self, model: Model) -> list[str]:
        """The parameter sets *model* is analysed in: those of :attr:`sets` it has, in the recipe's order; when
        it has none and the recipe does not name its sets, all of the model's own (empty when the recipe names
        sets the model lacks: :func:`check_recipe` refuses that)."""
        own = [s for s in self.sets if s in model.parameter_sets]
        return own if own or self.named("sets") else list(model.parameter_sets)

    def model_ride_set(self, model: Model) -> str | None:
        """The parameter set of *model*'s ride section and index row: :attr:`ride_set` when the model has it,
        else the first set it is analysed in (None for a model without sets)."""
        if self.ride_set in model.parameter_sets:
            return self.ride_set
        return next(iter(self.model_sets(model)), None)

    def ride_section_note(self, model: Model, label: str | None = None) -> str | None:
        """What the index, the page and the CLI say when the recipe assesses rides but *model* (the variant
        *label*) has no ``[ride]`` section: it is in no ride table; None otherwise."""
        if "ride" not in self.analyses or not self.excitations or model.spec.ride:
            return None
        return (
            f"{label or model.name}: its model has no [ride] section (which outputs are the operator's and "
            "the floor's), so its ride is not assessed; add one (the model-file reference, [ride])"
        )

    def ride_set_note(self, model: Model, label: str | None = None) -> str | None:
        """What the index, the page and the CLI say when *model* (the variant *label*) lacks the ride set:
        which set its ride rows use instead; None when it has the ride set or assesses no ride."""
        if (
            "ride" not in self.analyses
            or not self.excitations
            or not model.spec.ride
            or self.ride_set in model.parameter_sets
        ):
            return None
        used = self.model_ride_set(model)
        return (
            f"{label or model.name}: no parameter set {self.ride_set!r} (the recipe's ride_set; its sets: "
            f"{', '.join(model.parameter_sets)}): its ride is assessed in {used!r}"
        )

    def model_nonlinear_sets(self, model: Model) -> list[str]:
        """The parameter sets of *model*'s linearized-against-integrated comparison: those of
        :attr:`nonlinear_sets` it has, else its ride set."""
        own = [s for s in self.nonlinear_sets if s in model.parameter_sets]
        ride = self.model_ride_set(model)
        return own or ([ride] if ride else [])

    @property
    def bundled_default(self) -> bool:
        """True when the recipe names neither models nor variants: it reports every bundled model."""
        return not self.models and not self.variants

    def fields(self) -> dict:
        """The recipe as plain data (what ``report.json`` records)."""
        return {
            "title": self.title,
            "models": list(self.models),
            "sets": list(self.sets),
            "freq_min": self.freq_min,
            "freq_max": self.freq_max,
            "n_freq": self.n_freq,
            "excitations": list(self.excitations),
            "ride_set": self.ride_set,
            "hours": self.hours,
            "ride_method": self.ride_method,
            "nonlinear_amplitude": self.nonlinear_amplitude,
            "nonlinear_sets": list(self.nonlinear_sets),
            "design": self.design,
            "overrides": dict(self.overrides),
            "vary": {k: list(v) for k, v in self.vary.items()},
            "variants": [{"name": v.name, "model": v.model, "overrides": dict(v.overrides)} for v in self.variants],
            "analyses": list(self.analyses),
            "speeds": [float(v) for v in self.speeds],
            "criteria": None if self.criteria is None else list(self.criteria),
        }


def _finite_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


_RECIPE_TYPES = {
    "title": (str,),
    "models": (list, str),
    "sets": (list, str),
    "freq_min": (float,),
    "freq_max": (float,),
    "n_freq": (int,),
    "excitations": (list, str),
    "ride_set": (str,),
    "hours": (float,),
    "ride_method": (str,),
    "nonlinear_amplitude": (float,),
    "nonlinear_sets": (list, str),
    "design": (bool,),
    "overrides": (dict,),
    "vary": (dict,),
    "variants": (list, dict),
    "analyses": (list, str),
    "speeds": (tuple,),
    "criteria": (list, str),
}
#: keys only a model file has: a TOML file with one of them is a model, not a recipe
_MODEL_KEYS = ("name", "coordinates", "extends", "bodies", "links")


def _key_lines(text: str) -> dict[str, int]:
    lines = {}
    for number, line in enumerate(text.splitlines(), 1):
        match = re.match(r"\s*\[*\s*([A-Za-z_][A-Za-z0-9_]*)\s*[=\]]", line)
        if match:
            lines.setdefault(match.group(1), number)
    return lines


def _variant_lines(text: str) -> list[int]:
    return [n for n, line in enumerate(text.splitlines(), 1) if re.match(r"\s*\[\[\s*variants\s*\]\]", line)]


def is_recipe_file(path: str | Path) -> bool:
    """True for a ``.toml`` file that is a report recipe: it has none of a model file's top-level keys.

    A file that cannot be read or parsed counts as a recipe unless it has a ``[[coordinates]]`` table, so
    that :func:`load_recipe` (or the model loader) reports what is wrong with it.
    """
    path = Path(path)
    if path.suffix != ".toml" or not path.is_file():
        return False
    try:
        text = read_user_file(path, "report recipe", RecipeError, max_bytes=MAX_RECIPE_BYTES)
        data = tomllib.loads(text)
    except (RecipeError, tomllib.TOMLDecodeError):
        try:
            return "[[coordinates]]" not in path.read_text(encoding="utf-8", errors="replace")[:MAX_RECIPE_BYTES]
        except OSError:
            return True
    return not any(k in data for k in _MODEL_KEYS)


def _clean_numbers(value, at: str, problems: list, *, lists: bool) -> dict | None:
    if not isinstance(value, dict):
        problems.append(
            f"{at}: must be a table of parameter = {'[values]' if lists else 'value'}, got {clip(repr(value), 60)}"
        )
        return None
    out = {}
    for k, v in value.items():
        vals = v if lists and isinstance(v, list) else [v]
        if (lists and not isinstance(v, list)) or not all(_finite_number(x) for x in vals):
            what = "a list of finite numbers" if lists else "a finite number"
            problems.append(f"{at}: {clip(k)} must be {what}, got {clip(repr(v), 60)}")
            continue
        out[k] = tuple(float(x) for x in vals) if lists else float(v)
    return out


def load_recipe(path: str | Path) -> ReportRecipe:
    """Read a report recipe (TOML; see ``reports/README.md``).

    Parameters
    ----------
    path : str or pathlib.Path
        The recipe file.

    Raises
    ------
    RecipeError
        The file is not a regular UTF-8 TOML file of at most
        :data:`MAX_RECIPE_BYTES`, or has unknown keys, values of the wrong type
        or out of range; every problem at once, as ``file:line: key: reason``.
    """
    path = Path(path)
    text = read_user_file(path, "report recipe", RecipeError, max_bytes=MAX_RECIPE_BYTES)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RecipeError(f"{path}: not valid TOML: {exc}") from None
    lines = _key_lines(text)
    problems = []

    def at(key):
        return f"{path}:{lines.get(key, '?')}: {key}"

    clean = {}
    for key, value in data.items():
        if key not in _RECIPE_TYPES:
            problems.append(
                f"{at(key)}: unknown key{did_you_mean(key, _RECIPE_TYPES)} (valid: {', '.join(_RECIPE_TYPES)})"
            )
            continue
        kind = _RECIPE_TYPES[key]
        if key in ("overrides", "vary"):
            numbers = _clean_numbers(value, at(key), problems, lists=key == "vary")
            if numbers is not None:
                clean[key] = numbers
        elif key == "variants":
            clean[key] = _variants(value, path, _variant_lines(text), problems)
        elif key == "speeds":
            if not isinstance(value, list) or not all(_finite_number(x) for x in value):
                problems.append(f"{at(key)}: must be a list of speeds in m/s, got {clip(repr(value), 60)}")
                continue
            clean[key] = tuple(float(x) for x in value)
        elif kind[0] is list:
            if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
                problems.append(f"{at(key)}: must be a list of strings, got {clip(repr(value), 60)}")
                continue
            clean[key] = tuple(value)
        elif kind[0] is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                problems.append(f"{at(key)}: must be a number, got {clip(repr(value), 60)}")
                continue
            clean[key] = float(value)
        elif kind[0] is int:
            if isinstance(value, bool) or not isinstance(value, int):
                problems.append(f"{at(key)}: must be an integer, got {clip(repr(value), 60)}")
                continue
            clean[key] = value
        elif kind[0] is bool:
            if not isinstance(value, bool):
                problems.append(f"{at(key)}: must be true or false, got {clip(repr(value), 60)}")
                continue
            clean[key] = value
        else:
            if not isinstance(value, str):
                problems.append(f"{at(key)}: must be a string, got {clip(repr(value), 60)}")
                continue
            clean[key] = value
    if problems:
        raise RecipeError(problems)
    base = path.parent
    for key in ("models", "excitations"):
        if key in clean:
            clean[key] = tuple(_beside(v, base) for v in clean[key])
    if "variants" in clean:
        clean["variants"] = tuple(dataclasses.replace(v, model=_beside(v.model, base)) for v in clean["variants"])
    try:
        return ReportRecipe(**clean, path=str(path), lines=lines)
    except RecipeError as exc:
        raise RecipeError([f"{path}: {p}" for p in exc.problems]) from None


def _beside(name: str, base: Path) -> str:
    """A relative file path of a recipe, read from the recipe's folder when the file is there."""
    path = Path(name)
    if not path.is_absolute() and (base / path).is_file():
        return str(base / path)
    return name


def _variants(value, path: Path, lines: list[int], problems: list) -> tuple[VariantSpec, ...]:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        problems.append(f"{path}: variants: must be [[variants]] tables with name, model and overrides")
        return ()
    out = []
    for k, table in enumerate(value):
        line = lines[k] if k < len(lines) else None
        where = f"{path}:{line or '?'}: variants"
        unknown = sorted(set(table) - {"name", "model", "overrides"})
        if unknown:
            problems.append(
                f"{where}: unknown key(s) {', '.join(clip(u) for u in unknown)} (valid: name, model, overrides)"
            )
        name, model = table.get("name"), table.get("model")
        if not isinstance(name, str) or not isinstance(model, str):
            problems.append(f"{where}: name and model must be strings, got {clip(repr(name))}, {clip(repr(model))}")
            continue
        overrides = _clean_numbers(table.get("overrides", {}), f"{where}: {name}: overrides", problems, lists=False)
        out.append(VariantSpec(name, model, overrides or {}, line))
    return tuple(out)


def recipe_models(recipe: ReportRecipe) -> list[Model]:
    """The models a recipe names (every bundled model when it names neither models nor variants).

    Raises
    ------
    RecipeError
        A name is neither a bundled model nor a model file (``file:line``, the valid names), or a model file
        is malformed; every problem at once.
    """
    names = list(recipe.models) or (bundled_models() if recipe.bundled_default else [])
    models, problems = [], []
    for name in names:
        try:
            models.append(load(name))
        except SymrideError as err:
            problems.append(f"{recipe.where('models')}models: {err.problems[0]}")
    if problems:
        raise RecipeError(problems)
    return models


def check_recipe(recipe: ReportRecipe, models: Sequence[Model]) -> None:
    """Check that *recipe* fits *models* (and its named variants' models) before anything is computed.

    Raises
    ------
    RecipeError
        A model has none of the recipe's parameter sets, a set the recipe
        names exists in no model, an excitation is unknown, a variant's
        model cannot be loaded, or an override or grid parameter is not a
        parameter of its model; every problem at once, with ``file:line``
        for a recipe read from a file.
    """
    problems = []
    variant_models = []
    at = recipe.where
    for spec in recipe.variants:
        where = f"{recipe.path}:{spec.line or '?'}: " if recipe.path else ""
        try:
            variant_models.append((spec, load(spec.model), where))
        except SymrideError as err:
            problems.append(f"{where}variants: {spec.name}: {err.problems[0]}")
    every = list(models) + [m for _, m, _ in variant_models]
    for model in dict.fromkeys(every):
        if not recipe.model_sets(model):
            problems.append(
                f"{at('sets')}sets: model {model.name!r} has none of the recipe's parameter sets "
                f"{', '.join(recipe.sets)} (its sets: {', '.join(model.parameter_sets)})"
            )
    valid = sorted({s for m in every for s in m.parameter_sets})
    for name in recipe.sets if recipe.named("sets") else ():
        if every and not any(name in m.parameter_sets for m in every):
            problems.append(
                f"{at('sets')}sets: parameter set {name!r} exists in none of the models"
                f"{did_you_mean(name, valid)} (their sets: {', '.join(valid)})"
            )
    if (
        recipe.excitations
        and "ride" in recipe.analyses
        and every
        and recipe.named("ride_set")
        and not any(recipe.ride_set in m.parameter_sets for m in every)
    ):
        problems.append(
            f"{at('ride_set')}ride_set: {recipe.ride_set!r} exists in none of the models"
            f"{did_you_mean(recipe.ride_set, valid)} (their sets: {', '.join(valid)})"
        )
    for exc in recipe.excitations:
        try:
            get_excitation(exc)
        except SymrideError as err:
            problems.append(f"{at('excitations')}excitations: {excerpt(exc)}: {err.problems[0]}")
    checks = [(m, f"{at('overrides')}overrides", k) for m in every for k in recipe.overrides]
    checks += [(m, f"{at('vary')}vary", k) for m in models for k in recipe.vary]
    checks += [
        (m, f"{where}variants: {spec.name}: overrides", k) for spec, m, where in variant_models for k in spec.overrides
    ]
    for model, what, key in checks:
        primary = [p.name for p in model.symbolic.primary_parameters]
        if key not in primary:
            problems.append(
                f"{what}: {clip(key)} is not a parameter of model {model.name!r}"
                f"{did_you_mean(key, primary)} (valid: {', '.join(primary)})"
            )
    if problems:
        raise RecipeError([p if recipe.path else f"report recipe: {p}" for p in dict.fromkeys(problems)])


@dataclass(frozen=True)
class ReportVariant:
    """One page of a report: a model with the overrides of its variant.

    Attributes
    ----------
    label : str
        What the page and the comparison index call it: the model name, the
        recipe's variant name, or ``model (K7=6000, C7=500)``.
    model : Model
        The model with the overrides applied (:meth:`Model.variant`).
    overrides : dict of str to float
    base : Model
        The model as loaded, without overrides.
    """

    label: str
    model: Model
    overrides: Mapping[str, float]
    base: Model

    @property
    def slug(self) -> str:
        """A file-name stem: the label's letters, digits, ``_``, ``-`` and ``.`` only."""
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", self.label.replace("=", "-")).strip("_.-") or "model"


def _label(name: str, overrides: Mapping[str, float]) -> str:
    return f"{name} ({', '.join(f'{k}={v:g}' for k, v in overrides.items())})" if overrides else name


def plan_variants(recipe: ReportRecipe, models: Sequence[Model]) -> list[ReportVariant]:
    """The pages of a report: each model of *models* over the recipe's grid, then the named variants.

    *models* are the recipe's models as loaded (the CLI loads ``recipe.models``
    or every bundled model); the named variants' models are loaded here.

    Raises
    ------
    RecipeError
        Through :func:`check_recipe`: a parameter, set or variant model that does not fit.
    """
    check_recipe(recipe, models)
    variant_models = [load(v.model) for v in recipe.variants]
    grid = [dict(zip(recipe.vary, combo)) for combo in itertools.product(*recipe.vary.values())] or [{}]
    out = []
    for model in models:
        for point in grid:
            overrides = {**recipe.overrides, **point}
            shown = {**model.overrides, **point}  # a model passed as a variant keeps its overrides
            out.append(
                ReportVariant(
                    _label(model.name, shown),
                    model.variant(**overrides) if overrides else model,
                    {**model.overrides, **overrides},
                    model,
                )
            )
    for spec, model in zip(recipe.variants, variant_models):
        overrides = {**recipe.overrides, **spec.overrides}
        out.append(ReportVariant(spec.name, model.variant(**overrides) if overrides else model, overrides, model))
    if len(out) > MAX_VARIANTS:
        raise RecipeError(f"report recipe: {len(out)} variants, more than {MAX_VARIANTS} pages")
    return out

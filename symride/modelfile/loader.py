"""Read a declarative model file (TOML) into a validated model definition.

The file is data: it is parsed with :mod:`tomllib` and every expression with
the restricted parser of :mod:`symride.modelfile.exprparse`; nothing in it
is executed.  Every problem is reported at once, each as
``path:line: where: reason``.  The format is documented in
``docs/model-files.md``; the bundled models in ``models/`` are examples.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from pathlib import Path

from .._io import clip, excerpt, read_user_file
from ..errors import ModelError, ModelFileError
from ..symbolic.quantities import QUANTITIES
from .builder import ModelBuilder, link_law_keys
from .compose import COMPOSE_KEYS, fill_composition, own_parameters
from .files import bundled_dir, check_keys, read_model_data, read_with_bases
from .spec import RIDE_KEYS, RIDE_POINTS, ModelSpec

__all__ = ["load_model_file", "parse_model_text", "read_model_data", "bundled_dir"]

_TOP = {
    "name",
    "title",
    "description",
    "thesis",
    "extends",
    "coordinates",
    "inputs",
    "parameters",
    "bodies",
    "links",
    "outputs",
    "sets",
    "report",
    "notes",
    "ride",
    *COMPOSE_KEYS,
}


_VAR_KEYS = {"name", "quantity", "description", "display"}
_PARAM_KEYS = {"quantity", "description", "display", "derived", "unit"}
_BODY_KEYS = {"name", "mass", "translation", "rotation", "description"}
_LINK_KEYS = {"name", "deflection", "description"}  # and the law table's kinds (link_law_keys)
_OUTPUT_KEYS = {"name", "expr", "quantity", "description"}
_SET_KEYS = {"description", "base", "values", "assumed", "submodels", "sources"}
_BARE_OR_QUOTED = r"""(?:[A-Za-z0-9_-]+|"[^"]*"|'[^']*')"""
_KEY_LINE = re.compile(rf"^\s*({_BARE_OR_QUOTED}(?:\s*\.\s*{_BARE_OR_QUOTED})*)\s*=")
#: arrays of tables whose entries are found by their name key
_NAMED_SECTIONS = ("coordinates", "inputs", "bodies", "links", "outputs", "submodels", "points")


def _key_parts(text: str) -> tuple:
    """The parts of a TOML dotted key, quotes and escapes resolved: ``sets."a b".values`` -> ``("sets", "a b",
    "values")``."""
    try:
        data = tomllib.loads(f"{text} = 0")
    except tomllib.TOMLDecodeError:
        return tuple(part.strip().strip("\"'") for part in text.split("."))
    parts = []
    while isinstance(data, dict) and len(data) == 1:
        ((key, data),) = data.items()
        parts.append(key)
    return tuple(parts)


class _LineIndex:
    """Find the line of a location such as ``("links", "seat", "deflection")``."""

    def __init__(self, text: str):
        self.index: dict[tuple, int] = {}
        section: tuple = ()
        ordinals: dict[str, int] = {}
        for number, line in enumerate(text.splitlines(), 1):
            stripped = line.split("#", 1)[0].strip()
            if stripped.startswith("[["):
                array = ".".join(_key_parts(stripped.strip("[] ")))
                section = (array,)
                self.index.setdefault(section, number)
                # entries without a name (connections) are found by position: ("connections", "0")
                self.index.setdefault((array, str(ordinals.get(array, 0))), number)
                if array not in _NAMED_SECTIONS:
                    section = (array, str(ordinals.get(array, 0)))
                ordinals[array] = ordinals.get(array, 0) + 1
                continue
            if stripped.startswith("["):
                section = _key_parts(stripped.strip("[] "))
                self.index.setdefault(section, number)
                continue
            match = _KEY_LINE.match(stripped)
            if not match:
                continue
            key = _key_parts(match.group(1))
            if key == ("name",) and len(section) == 1 and section[0] in _NAMED_SECTIONS:
                value = stripped.split("=", 1)[1].strip().strip("\"'")
                section = (section[0], value)
                self.index.setdefault(section, number)
                continue
            for n in range(1, len(key) + 1):
                self.index.setdefault(section + key[:n], number)
            # inline tables: parameters.X = {...} or values = {K1 = 1, ...}
            for inner in re.findall(r"([A-Za-z0-9_]+)\s*=", stripped[match.end() :]):
                self.index.setdefault(section + key + (inner,), number)

    def line(self, loc: tuple) -> int | None:
        loc = tuple(re.sub(r"\[\d+\]$", "", str(x)) for x in loc)  # translation[0] is at translation
        # a namespaced name (seat.K7) is one part of a location, and two parts of a TOML key
        for n in range(len(loc), 0, -1):
            for key in (tuple(part for x in loc[:n] for part in x.split(".")), loc[:n]):
                if key in self.index:
                    return self.index[key]
        return None


_STR = (str,)
_EXPR = (str, int, float)
#: expected TOML types of the keys of each kind of entry
_TYPES = {
    "variable": {"name": _STR, "quantity": _STR, "description": _STR, "display": _STR},
    "parameter": {"quantity": _STR, "description": _STR, "display": _STR, "derived": _EXPR, "unit": _STR},
    "body": {"name": _STR, "mass": _EXPR, "translation": (list,), "rotation": (list,), "description": _STR},
    "link": {"name": _STR, "deflection": _EXPR, "description": _STR},
    "output": {"name": _STR, "expr": _EXPR, "quantity": _STR, "description": _STR},
    "set": {"description": _STR, "base": _STR, "values": (Mapping,), "assumed": (Mapping,), "sources": (Mapping,)},
}
_TYPE_NAMES = {str: "a string", int: "a number", float: "a number", list: "an array", Mapping: "a table"}


#: the model name problems are reported under when the file has none
_UNNAMED = "unnamed"


def _bad_types(entry: Mapping, kind: str, loc: tuple, problems: list) -> set:
    """Check the TOML types of *entry*'s keys; the keys whose value is wrong (each reported)."""
    bad = set()
    for key, types in _TYPES[kind].items():
        if key not in entry:
            continue
        value = entry[key]
        if isinstance(value, bool) or not isinstance(value, types):
            wanted = " or ".join(dict.fromkeys(_TYPE_NAMES[t] for t in types))
            problems.append((loc + (key,), f"must be {wanted}, got {type(value).__name__} {clip(repr(value), 60)}"))
            bad.add(key)
    if kind == "body":
        for key in ("translation", "rotation"):
            items = entry.get(key, [])
            if not isinstance(items, list):
                continue
            for i, item in enumerate(items):
                good = (
                    isinstance(item, _EXPR) and not isinstance(item, bool)
                    if key == "translation"
                    else isinstance(item, list) and all(isinstance(x, _EXPR) and not isinstance(x, bool) for x in item)
                )
                if not good:
                    what = "an expression string" if key == "translation" else "an [inertia, angle] pair of strings"
                    problems.append((loc + (f"{key}[{i}]",), f"must be {what}, got {clip(repr(item), 60)}"))
                    bad.add(key)
    if kind == "set" and isinstance(entry.get("assumed", {}), Mapping):
        for name, value in entry.get("assumed", {}).items():
            if not isinstance(value, str):
                problems.append(
                    (
                        loc + ("assumed", name),
                        f"must be a string (the reason for the value), got {clip(repr(value), 60)}",
                    )
                )
                bad.add("assumed")
    return bad


#: keys that only describe an entry: a wrong one is reported and the entry used without it
_DESCRIPTIVE = {"description", "display", "unit"}


def _usable(entry: Mapping, kind: str, loc: tuple, problems: list) -> tuple[bool, dict]:
    """Whether *entry* can be declared (its name and the keys it needs have the right types), and the
    entry without the descriptive keys that have not."""
    bad = _bad_types(entry, kind, loc, problems)
    return not bad - _DESCRIPTIVE, {k: v for k, v in entry.items() if k not in bad}


def _name_ok(entry: Mapping, loc: tuple, problems: list) -> bool:
    name = entry.get("name")
    if name is None:
        return False
    if not isinstance(name, str):
        problems.append((loc, f"name must be a string, got {type(name).__name__} {clip(repr(name), 60)}"))
        return False
    return True


def _entries(data: Mapping, key: str, problems: list) -> list:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        problems.append(((key,), f"must be an array of tables ([[{key}]])"))
        return []
    return value


def _prefixes(data: Mapping) -> list[str]:
    subs = data.get("submodels", [])
    return (
        [s["name"] for s in subs if isinstance(s, Mapping) and isinstance(s.get("name"), str)]
        if isinstance(subs, list)
        else []
    )


def _flatten(values, prefixes: list) -> dict:
    """``{seat = {K7 = 1}}`` -> ``{"seat.K7": 1}`` for the sub-model prefixes; other keys unchanged."""
    out = {}
    for key, value in values.items():
        if key in prefixes and isinstance(value, Mapping):
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def _named(data: Mapping, kind: str, builder: ModelBuilder, problems: list, required: tuple = ()):
    """The entries of the array of tables *kind* that can be declared, as (name, location, entry); every
    other one is reported and left out of the builder's checks."""
    for i, entry in enumerate(_entries(data, kind, problems)):
        name = entry.get("name")
        loc = (kind, name if isinstance(name, str) else i)
        check_keys(entry, _KEYS[kind] | set(link_law_keys()) if kind == "links" else _KEYS[kind], loc, problems)
        missing = [k for k in ("name", *required) if k not in entry]
        if missing:
            problems.append(
                (
                    loc,
                    f"entry without {' and '.join(missing)} (a{'n' if kind[0] in 'aeiou' else ''} "
                    f"{_SINGULAR[kind]} needs {' and '.join(('name', *required))})",
                )
            )
            builder.leave_out(kind, name if isinstance(name, str) else None)
            continue
        if not _name_ok(entry, loc, problems):
            builder.leave_out(kind, None)
            continue
        ok, entry = _usable(entry, _KIND[kind], loc, problems)
        if not ok:
            builder.leave_out(kind, name)
            continue
        yield name, loc, entry


_KEYS = {
    "coordinates": _VAR_KEYS,
    "inputs": _VAR_KEYS,
    "bodies": _BODY_KEYS,
    "links": _LINK_KEYS,
    "outputs": _OUTPUT_KEYS,
}
_KIND = {"coordinates": "variable", "inputs": "variable", "bodies": "body", "links": "link", "outputs": "output"}
_SINGULAR = {"coordinates": "coordinate", "inputs": "input", "bodies": "body", "links": "link", "outputs": "output"}


def _fill_builder(data: Mapping, builder: ModelBuilder, problems: list) -> None:
    check_keys(data, _TOP, (), problems)
    prefixes = _prefixes(data)
    for key in ("title", "description", "thesis"):
        if key in data and not isinstance(data[key], str):
            problems.append(((key,), f"must be a string, got {type(data[key]).__name__} {clip(repr(data[key]), 60)}"))
    for kind, method in (("coordinates", builder.coordinate), ("inputs", builder.input)):
        for name, _, entry in _named(data, kind, builder, problems):
            method(name, entry.get("quantity", "translation"), entry.get("description", ""), entry.get("display"))
    params = data.get("parameters", {})
    if not isinstance(params, Mapping):
        problems.append((("parameters",), "must be a table of parameter tables"))
        builder.leave_out("parameters", None)
        params = {}
    params = own_parameters(params, prefixes)
    for name, entry in params.items():
        loc = ("parameters", name)
        if not isinstance(entry, Mapping):
            problems.append((loc, "must be a table with at least quantity = ..."))
            builder.leave_out("parameters", name)
            continue
        check_keys(entry, _PARAM_KEYS, loc, problems)
        ok, entry = _usable(entry, "parameter", loc, problems)
        if not ok or "quantity" not in entry:
            if ok:
                problems.append((loc, f"missing quantity (valid: {', '.join(sorted(QUANTITIES))})"))
            builder.leave_out("parameters", name)
            continue
        builder.parameter(
            name, entry["quantity"], entry.get("description", ""), entry.get("display"), entry.get("derived")
        )
        if "unit" in entry:
            from_quantity = builder_unit(entry["quantity"])
            if from_quantity is not None and entry["unit"] != from_quantity:
                problems.append(
                    (
                        loc + ("unit",),
                        f"unit {excerpt(entry['unit'], 30)} does not match "
                        f"the quantity {entry['quantity']!r} (SI unit {from_quantity!r}); values are SI",
                    )
                )
    for name, _, entry in _named(data, "bodies", builder, problems):
        builder.body(
            name,
            mass=entry.get("mass"),
            translation=entry.get("translation", []),
            rotation=entry.get("rotation", []),
            description=entry.get("description", ""),
        )
    for name, loc, entry in _named(data, "links", builder, problems, ("deflection",)):
        kinds = link_law_keys()
        laws = {k: v for k, v in entry.items() if k in kinds}
        bad = [k for k, v in laws.items() if isinstance(v, bool) or not isinstance(v, (str, int, float, Mapping))]
        for k in bad:
            problems.append((loc + (k,), f"must be a coefficient expression or a table, got {clip(repr(laws[k]), 60)}"))
        if bad:
            builder.leave_out("links", name)
            continue
        builder.link(name, entry["deflection"], description=entry.get("description", ""), **laws)
    for name, _, entry in _named(data, "outputs", builder, problems, ("expr",)):
        builder.output(name, entry["expr"], entry.get("quantity", "translation"), entry.get("description", ""))
    _fill_sets(data, builder, problems, prefixes)
    report = data.get("report", {})
    if _report_ok(report, problems):
        builder.report = dict(report)
    ride = data.get("ride", {})
    if not isinstance(ride, Mapping):
        problems.append((("ride",), f"must be a table ({', '.join(RIDE_KEYS)})"))
    elif _ride_ok(ride, problems):
        builder.ride = dict(ride)
    notes = data.get("notes", {})
    if not isinstance(notes, Mapping):
        problems.append((("notes",), "must be a table of strings or arrays of strings"))
        notes = {}
    clean_notes = {}
    for key, value in notes.items():
        items = value if isinstance(value, list) else [value]
        if not all(isinstance(x, str) for x in items):
            problems.append((("notes", key), f"must be a string or an array of strings, got {clip(repr(value), 60)}"))
            continue
        clean_notes[key] = items
    builder.notes = clean_notes


def _fill_sets(data: Mapping, builder: ModelBuilder, problems: list, prefixes: list) -> None:
    sets = data.get("sets", {})
    if not isinstance(sets, Mapping):
        problems.append((("sets",), "must be a table of parameter-set tables"))
        builder.leave_out("sets", None)
        sets = {}
    for name, entry in sets.items():
        loc = ("sets", name)
        if not isinstance(entry, Mapping) or not isinstance(entry.get("values", {}), Mapping):
            problems.append((loc, "must be a table with a values table"))
            builder.leave_out("sets", name)
            continue
        check_keys(entry, _SET_KEYS, loc, problems)
        ok, entry = _usable(entry, "set", loc, problems)
        sources = entry.get("submodels", {})
        if not isinstance(sources, Mapping) or not all(isinstance(v, str) for v in sources.values()):
            problems.append(
                (loc + ("submodels",), f'must be a table of sub-model = "set name", got {clip(repr(sources), 60)}')
            )
            ok = False
        elif sources and not prefixes:
            problems.append(
                (loc + ("submodels",), "only a composed model (with [[submodels]]) takes sets from sub-models")
            )
            ok = False
        if not ok:
            builder.leave_out("sets", name)
            continue
        builder.parameter_set(
            name,
            _flatten(entry.get("values", {}), prefixes),
            base=entry.get("base"),
            assumed=_flatten(entry.get("assumed", {}), prefixes),
            description=entry.get("description", ""),
            submodels=sources,
            sources=_flatten(entry.get("sources", {}), prefixes),
        )


#: keys of a model file's [report] table
_REPORT_KEYS = {"transmissibility", "onoff_amplitude"}


def _report_ok(report, problems: list) -> bool:
    if not isinstance(report, Mapping):
        problems.append((("report",), "must be a table (transmissibility = [[input, output], ...])"))
        return False
    before = len(problems)
    check_keys(report, _REPORT_KEYS, ("report",), problems)
    pairs = report.get("transmissibility", [])
    if not isinstance(pairs, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p) for p in pairs
    ):
        problems.append(
            (
                ("report", "transmissibility"),
                f"must be an array of [input, output] pairs of names, got {clip(repr(pairs), 60)}",
            )
        )
        return False
    amp = report.get("onoff_amplitude", 1.0)
    if isinstance(amp, bool) or not isinstance(amp, (int, float)) or not 0 < amp <= 1000:
        problems.append(
            (
                ("report", "onoff_amplitude"),
                f"must be a harmonic base acceleration in (0, 1000] m/s^2, got {clip(repr(amp), 60)}",
            )
        )
        return False
    return len(problems) == before


def _ride_ok(ride: Mapping, problems: list) -> bool:
    ok = True
    for part in RIDE_POINTS:
        table = ride.get(part, {})
        if not isinstance(table, Mapping) or not all(isinstance(v, str) for v in table.values()):
            problems.append((("ride", part), f'must be a table of axis = "output name", got {clip(repr(table), 60)}'))
            ok = False
    links = ride.get("suspension", [])
    if not isinstance(links, list) or not all(isinstance(x, str) for x in links):
        problems.append((("ride", "suspension"), f"must be an array of link names, got {clip(repr(links), 60)}"))
        ok = False
    return ok


def builder_unit(quantity: str) -> str | None:
    """SI unit of a quantity name, or None when the name is unknown."""
    return QUANTITIES[quantity].unit if quantity in QUANTITIES else None


def parse_model_text(text: str, source: str = "<string>", *, _chain: tuple = ()) -> ModelSpec:
    """Validate and derive a model from TOML *text*; *source* names it in messages.

    A file with ``[[submodels]]`` is a composed model (see
    :mod:`symride.modelfile.compose`); ``_chain`` is the files being
    composed around this one (internal: it bounds nesting and finds cycles).

    Raises
    ------
    ModelFileError
        With every problem as ``source:line: where: reason``.
    """
    data, digest_bytes = read_with_bases(text, source)
    problems: list[tuple[tuple, str]] = []
    name = data.get("name")
    if not isinstance(name, str):
        problems.append((("name",), f'missing top-level name = "..." (a string), got {clip(repr(name), 60)}'))
        name = _UNNAMED
    builder = ModelBuilder(
        name,
        title=data.get("title", "") if isinstance(data.get("title", ""), str) else "",
        description=data.get("description", "") if isinstance(data.get("description", ""), str) else "",
    )
    builder.source = source
    builder.digest_source = digest_bytes
    if "submodels" in data:
        chain = _chain or ((str(Path(source).resolve()),) if not source.startswith("<") else ())
        builder.digest_source += fill_composition(data, builder, problems, source, parse_model_text, chain)
    elif "connections" in data:
        problems.append((("connections",), "connections need [[submodels]] to connect"))
    _fill_builder(data, builder, problems)
    builder.problems.extend(problems)
    index = _LineIndex(text)
    try:
        spec = builder.build()
    except ModelError as exc:
        # in the order of the file: each problem at its line (those without one first)
        found = sorted(
            ((index.line(loc) or 0, loc, message) for loc, message in zip(exc.locations, exc.problems)),
            key=lambda item: item[0],
        )
        err = ModelFileError([f"{source}:{line or '?'}: {message}" for line, _, message in found])
        err.locations = [loc for _, loc, _ in found]
        raise err from None
    if "thesis" in data:
        spec.notes.setdefault("thesis_reference", [str(data["thesis"])])
    return spec


def load_model_file(path: str | Path) -> ModelSpec:
    """Read the model file at *path* (TOML).

    Raises
    ------
    ModelFileError
        The file is missing, not UTF-8, not TOML, or describes an invalid
        model; the message names the file and line.
    """
    path = Path(path)
    return parse_model_text(read_user_file(path, "model file", ModelFileError), str(path))

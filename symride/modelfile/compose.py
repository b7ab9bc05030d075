"""Model files that compose other models: ``[[submodels]]`` and ``[[connections]]``.

A composed model file names its sub-models (bundled names, or paths relative
to its own folder, with the rules of ``extends``), each under a prefix that
namespaces all its names, and connects sub-model inputs to motions of the
rest of the system::

    [[submodels]]
    name = "cab"
    model = "cab5"
    [[submodels]]
    name = "seat"
    model = "bounce_seat_on_floor"

    [[connections]]
    inputs = ["seat.z0", "seat.theta0"]
    to = ["cab.operator_z", "cab.theta2"]

    [parameters]
    seat.h = { derived = "cab.h1" }          # tie a sub-model parameter

Everything else (own coordinates, inputs, bodies, links, outputs, sets,
``[ride]``, ``[report]``) is written as in any model file and may use the
namespaced names.  The format is documented in ``docs/model-files.md``.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from .._io import clip, excerpt, read_user_file
from ..errors import ModelError
from .builder import ModelBuilder
from .files import check_keys, resolve_model_ref

__all__ = ["fill_composition", "MAX_COMPOSE_DEPTH", "MAX_SUBMODELS", "COMPOSE_KEYS"]

#: how deep composed models may nest (a composed model as a sub-model)
MAX_COMPOSE_DEPTH = 6
#: most sub-models in one composed model
MAX_SUBMODELS = 32
#: top-level keys a composed model file adds
COMPOSE_KEYS = ("submodels", "connections")
_SUB_KEYS = {"name", "model", "description"}
_CONNECTION_KEYS = {"inputs", "to", "description"}
_TIE_KEYS = {"derived", "description", "display"}


def _strings(value) -> list | None:
    if isinstance(value, str):
        return [value]
    if isinstance(value, list) and all(isinstance(v, (str, int, float)) and not isinstance(v, bool) for v in value):
        return value
    return None


def fill_composition(data: Mapping, builder: ModelBuilder, problems: list, source: str,
                     parse: Callable, chain: tuple) -> bytes:
    """Add the sub-models, connections and ties of *data* to *builder*.

    *parse* is the loader's ``parse_model_text`` (a sub-model may itself be
    composed); *chain* the files being read, outermost first.  Returns the
    bytes of the sub-model files, for the composed model's digest.
    """
    subs = data.get("submodels", [])
    if not isinstance(subs, list) or not all(isinstance(s, Mapping) for s in subs):
        problems.append((("submodels",), "must be an array of tables ([[submodels]])"))
        subs = []
    if len(subs) > MAX_SUBMODELS:
        problems.append((("submodels",), f"at most {MAX_SUBMODELS} sub-models, got {len(subs)}"))
        subs = subs[:MAX_SUBMODELS]
    if len(chain) >= MAX_COMPOSE_DEPTH:
        problems.append((("submodels",), f"composed models nest deeper than {MAX_COMPOSE_DEPTH}: "
                         f"{' -> '.join(chain)}"))
        return b""
    digest = b""
    prefixes = []
    for i, entry in enumerate(subs):
        name = entry.get("name")
        loc = ("submodels", name if isinstance(name, str) else i)
        check_keys(entry, _SUB_KEYS, loc, problems)
        if not isinstance(name, str) or not isinstance(entry.get("model"), str):
            problems.append((loc, "a sub-model needs name = \"prefix\" and model = \"bundled name or path\", "
                             f"got name {clip(repr(name), 40)}, model {clip(repr(entry.get('model')), 40)}"))
            continue
        if "." in name or not name.isidentifier():
            problems.append((loc + ("name",), f"sub-model name {excerpt(name)} must be a plain name "
                             "(letters, digits, '_'): it prefixes the names of the sub-model"))
            continue
        try:
            path = resolve_model_ref(entry["model"], source, "model")
        except ModelError as exc:
            problems.append((loc + ("model",), str(exc).split(": ", 1)[-1]))
            continue
        resolved = str(Path(path).resolve())
        if resolved in chain:
            problems.append((loc + ("model",), f"{entry['model']!r} includes itself: "
                             f"{' -> '.join(chain + (resolved,))}"))
            continue
        try:
            text = read_user_file(path, f"sub-model file (of {source})", ModelError)
            spec = parse(text, str(path), _chain=chain + (resolved,))
        except ModelError as exc:
            for message in exc.problems:
                problems.append((loc + ("model",), f"sub-model {entry['model']!r}: {message}"))
            builder.failed_prefixes.add(name)   # its connections are not checked again
            continue
        builder.submodel(name, spec)
        prefixes.append(name)
        digest += b"\0" + name.encode() + b"\0" + spec.digest.encode()
    connections = data.get("connections", [])
    if not isinstance(connections, list) or not all(isinstance(c, Mapping) for c in connections):
        problems.append((("connections",), "must be an array of tables ([[connections]])"))
        connections = []
    for i, entry in enumerate(connections):
        loc = ("connections", i)
        check_keys(entry, _CONNECTION_KEYS, loc, problems)
        ins, tos = _strings(entry.get("inputs")), _strings(entry.get("to"))
        if ins is None or tos is None:
            problems.append((loc, "a connection needs inputs = \"sub.input\" (or an array of them) and to = "
                             "\"expression\" (or an array, one per input), got inputs "
                             f"{clip(repr(entry.get('inputs')), 40)}, to {clip(repr(entry.get('to')), 40)}"))
            continue
        builder.connect(ins, tos, loc=loc)
    _fill_ties(data.get("parameters", {}), prefixes, builder, problems)
    return digest


def _fill_ties(params, prefixes: list, builder: ModelBuilder, problems: list) -> None:
    """Entries of ``[parameters]`` that name a sub-model's parameter: ``seat.h = { derived = "cab.h1" }``."""
    if not isinstance(params, Mapping):
        return
    ties = []
    for key, entry in params.items():
        if key in prefixes and isinstance(entry, Mapping):
            ties.extend((f"{key}.{sub}", value) for sub, value in entry.items())
        elif "." in str(key):
            ties.append((str(key), entry))
    for name, entry in ties:
        loc = ("parameters", name)
        if not isinstance(entry, Mapping) or not isinstance(entry.get("derived"), (str, int, float)):
            problems.append((loc, "a sub-model parameter here is tied to others: "
                             f"{name} = {{ derived = \"expression\" }}, got {clip(repr(entry), 60)}"))
            continue
        check_keys(entry, _TIE_KEYS, loc, problems)
        builder.tie(name, entry["derived"], description=str(entry.get("description", "")),
                    display=entry.get("display") if isinstance(entry.get("display"), str) else None)


def own_parameters(params: Mapping, prefixes: list) -> dict:
    """The entries of ``[parameters]`` that declare the composed model's own parameters."""
    return {k: v for k, v in params.items() if not (k in prefixes and isinstance(v, Mapping)) and "." not in str(k)}
